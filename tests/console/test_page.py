"""The console page driven in a real headless browser (Chromium through Selenium)."""
import csv
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import Select, WebDriverWait

import analogsim

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "patches" / "examples"


def wait(browser, cond, timeout=30):
    return WebDriverWait(browser, timeout, poll_frequency=0.05).until(lambda d: cond())


def open_console(browser, console):
    browser.get(console.url)
    wait(browser, lambda: browser.find_elements(By.CSS_SELECTOR, "#pots input"))
    wait(browser, lambda: "on" in button(browser, "RESET").get_attribute("class"))


def button(browser, mode):
    return browser.find_element(By.CSS_SELECTOR, f'button[data-mode="{mode}"]')


def dial(browser, pot, text):
    box = browser.find_element(By.ID, f"pot-{pot}")
    box.click()  # focused: the live display leaves it alone while it is typed in
    box.send_keys(Keys.CONTROL, "a")
    box.send_keys(text, Keys.ENTER)


def by_id(browser, name):
    return browser.find_element(By.ID, name)


def test_pot_operate_chart_dvm_and_save_match_a_run(browser, launch, tmp_path):
    """Van der Pol: P01 (mu) dialled to 0.8000, OPERATE for the patch's 40 s; the strip chart
    draws, the DVM on I02 (clicked on the drawing) reads what `analogsim run` gives with the
    same settings within 1e-6 V, and the saved patch runs to the same value."""
    console = launch(EXAMPLES / "vanderpol.yaml")
    open_console(browser, console)
    dial(browser, "P01", "0.8")
    wait(browser, lambda: by_id(browser, "ovp-P01").text == "0.8000")  # on its circle
    assert by_id(browser, "error").text == ""
    Select(by_id(browser, "pace")).select_by_value("fast")
    button(browser, "OPERATE").click()
    wait(browser, lambda: "on" in button(browser, "HOLD").get_attribute("class"))
    assert float(by_id(browser, "clock").text) == pytest.approx(40.0)
    assert int(by_id(browser, "chart").get_attribute("data-points")) == 2 * 2001  # 2 channels
    by_id(browser, "hit-I02").click()
    assert by_id(browser, "dvmsel").get_attribute("value") == "I02.out"
    volts = float(by_id(browser, "dvmval").get_attribute("data-volts"))

    patch = analogsim.load(EXAMPLES / "vanderpol.yaml")
    patch.components["P01"].set_param("setting", 0.8)
    want = analogsim.run(patch).final("I02")
    assert volts == pytest.approx(want, abs=1e-6)
    assert abs(want - analogsim.run(analogsim.load(EXAMPLES / "vanderpol.yaml")).final("I02")) > 1

    saved = tmp_path / "vdp-dialled.yaml"
    box = by_id(browser, "saveas")
    box.clear()
    box.send_keys(str(saved))
    by_id(browser, "save").click()
    wait(browser, lambda: by_id(browser, "saved").text == f"wrote {saved}")
    out = tmp_path / "run"
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    subprocess.run([sys.executable, "-m", "analogsim.cli", "run", str(saved), "--out", str(out)],
                   check=True, env=env, capture_output=True)
    with open(out / "traces.csv") as fh:
        last = list(csv.DictReader(fh))[-1]
    assert float(last["I02.out_V"]) == pytest.approx(volts, abs=1e-6)  # 9 digits in the CSV
    assert console.close(browser) == 0  # the page closed: the console stopped


def test_bad_setting_is_one_line_on_the_page_and_a_dial_drags(browser, launch):
    console = launch(EXAMPLES / "vanderpol.yaml")
    open_console(browser, console)
    knob = browser.find_element(By.CSS_SELECTOR, "#pot-P04").find_element(
        By.XPATH, "preceding-sibling::*[local-name()='svg']")
    ActionChains(browser).click_and_hold(knob).move_by_offset(0, -25).release().perform()
    # 0.002 per pixel upwards: 0.1600 + 25 * 0.002 = 0.2100, applied on release
    wait(browser, lambda: by_id(browser, "ovp-P04").text == "0.2100")
    assert by_id(browser, "pot-P04").get_attribute("value") == "0.2100"
    dial(browser, "P03", "1.5")
    wait(browser, lambda: by_id(browser, "error").text)
    assert by_id(browser, "error").text.endswith(
        "component P03: field setting: 1.5 is above the greatest allowed value 1.0")
    assert "bad" in by_id(browser, "pot-P03").get_attribute("class")
    assert by_id(browser, "ovp-P03").text == "0.6250"  # the pot was not turned
    assert console.close(browser) == 0


def test_misscaled_overload_lights_its_lamp(browser, launch):
    """misscaled.yaml at real time: I01's lamp lights (and no other), as the run predicts."""
    console = launch(EXAMPLES / "misscaled.yaml")
    open_console(browser, console)
    lamp = by_id(browser, "lamp-I01")
    assert "lit" not in lamp.get_attribute("class")
    button(browser, "OPERATE").click()
    wait(browser, lambda: "lit" in lamp.get_attribute("class"), timeout=10)
    t_lit = float(by_id(browser, "clock").text)
    assert 0.14 <= t_lit < 2.0
    for other in ("lamp-I02", "lamp-A01"):
        assert "lit" not in by_id(browser, other).get_attribute("class")
    assert console.close(browser) == 0


def test_repop_updates_the_xy_trace(browser, launch):
    """Rep-op at a 2 s period on Van der Pol: each cycle starts the X-Y trace again at the IC
    (X = 100 * P05 = 20 V); the IC pot turned to 0.1000 moves the next cycles' start to 10 V."""
    console = launch(EXAMPLES / "vanderpol.yaml")
    open_console(browser, console)
    period = by_id(browser, "period")
    period.clear()
    period.send_keys("2", Keys.ENTER)
    by_id(browser, "repop").click()
    button(browser, "OPERATE").click()
    xy = by_id(browser, "xy")
    wait(browser, lambda: by_id(browser, "cycle").text == "cycle 2", timeout=15)
    wait(browser, lambda: int(xy.get_attribute("data-points")) > 20)
    assert [float(v) for v in xy.get_attribute("data-first").split(",")] == \
        pytest.approx([20.0, 0.0], abs=1e-9)
    dial(browser, "P05", "0.1")
    time.sleep(0.2)
    n0 = int(by_id(browser, "cycle").text.split()[1])
    wait(browser, lambda: int(by_id(browser, "cycle").text.split()[1]) >= n0 + 1, timeout=15)
    wait(browser, lambda: int(xy.get_attribute("data-points")) > 20)
    assert [float(v) for v in xy.get_attribute("data-first").split(",")] == \
        pytest.approx([10.0, 0.0], abs=1e-9)
    assert console.close(browser) == 0

"""Screenshots of the console (docs/figures/console_*.png), taken with headless Chromium.

    python tools/console_screenshots.py

Starts ``analogsim console`` on each patch, runs it to the end of its OPERATE time, reads an
amplifier on the DVM and saves the whole page. Needs Debian's chromium and chromium-driver.
"""
from __future__ import annotations

import base64
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "console"))

from conftest import Launched, make_driver  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.support.ui import Select, WebDriverWait  # noqa: E402

#: patch, DVM signal, figure, (pot, setting) dialled first or None
SHOTS = [
    ("patches/examples/vanderpol.yaml", "I01", "console_vanderpol.png", ("P01", "0.6")),
    ("patches/mooring/dynamic_C_4seg.yaml", "A131", "console_caseC.png", None),
]


def shoot(driver, patch, signal, figure, pot):
    console = Launched(patch)  # relative to the repository: the page shows it so
    driver.get(console.url)
    wait = WebDriverWait(driver, 60, poll_frequency=0.1)
    wait.until(lambda d: d.find_elements(By.CSS_SELECTOR, "#pots input"))
    if pot:
        box = driver.find_element(By.ID, f"pot-{pot[0]}")
        box.click()
        box.clear()
        box.send_keys(pot[1] + "\n")
        time.sleep(0.3)
    Select(driver.find_element(By.ID, "pace")).select_by_value("fast")
    driver.find_element(By.CSS_SELECTOR, 'button[data-mode="OPERATE"]').click()
    wait.until(lambda d: "on" in d.find_element(
        By.CSS_SELECTOR, 'button[data-mode="HOLD"]').get_attribute("class"))
    driver.find_element(By.ID, f"hit-{signal}").click()
    driver.execute_script("document.getElementById('patch').scrollLeft = 0;")
    time.sleep(0.5)
    size = driver.execute_script("return [document.documentElement.scrollWidth, "
                                 "document.documentElement.scrollHeight]")
    shot = driver.execute_cdp_cmd("Page.captureScreenshot", {
        "format": "png", "captureBeyondViewport": True,
        "clip": {"x": 0, "y": 0, "width": size[0], "height": size[1], "scale": 1}})
    out = ROOT / "docs" / "figures" / figure
    out.write_bytes(base64.b64decode(shot["data"]))
    print(f"wrote {out.relative_to(ROOT)}")
    console.close(driver)


def main():
    driver = make_driver("1500,1000")
    try:
        for shot in SHOTS:
            shoot(driver, *shot)
    finally:
        driver.quit()


if __name__ == "__main__":
    main()

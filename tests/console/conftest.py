"""A real headless browser (Debian's Chromium through Selenium, its driver named explicitly so
Selenium Manager downloads nothing) and a console started the way a user starts it."""
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"


def make_driver(window="1500,1250"):
    """Headless Chromium through Selenium, the system's driver named (nothing downloaded)."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    assert os.path.exists(CHROMEDRIVER), "apt-get install chromium chromium-driver (.ci/run does)"
    opts = webdriver.ChromeOptions()
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--hide-scrollbars", f"--window-size={window}"):
        opts.add_argument(arg)
    opts.binary_location = CHROMIUM
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    driver.set_page_load_timeout(60)
    return driver


@pytest.fixture(scope="session")
def browser():
    driver = make_driver()
    yield driver
    driver.quit()


class Launched:
    """``analogsim console PATCH --port 0`` in a process of its own; ``url`` as it printed."""

    def __init__(self, patch, *args):
        env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
        self.proc = subprocess.Popen([sys.executable, "-m", "analogsim.cli", "console",
                                      str(patch), "--port", "0", *args], cwd=ROOT, env=env,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline()
        m = re.search(r"http://127\.0\.0\.1:\d+/", line)
        if not m:
            self.proc.kill()
            raise AssertionError(f"console did not start: {line}{self.proc.stderr.read()}")
        self.url = m.group(0)

    def close(self, browser):
        """Leave the page: the console stops by itself, every thread with it."""
        browser.get("about:blank")
        try:
            return self.proc.wait(timeout=30)
        finally:
            if self.proc.poll() is None:
                self.proc.kill()
                self.proc.wait()


@pytest.fixture
def launch():
    made = []

    def start(patch, *args):
        made.append(Launched(patch, *args))
        return made[-1]
    yield start
    for c in made:
        if c.proc.poll() is None:
            c.proc.kill()
            c.proc.wait()

"""Headless Chromium through Selenium (Debian's chromium, chromium-driver and
python3-selenium), for test_page.py and the screenshot of docs/serve.md."""

import os

from selenium import webdriver
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service


def chromium(width=1280, height=900):
    opts = Options()
    opts.binary_location = os.environ.get("TEXBAKE_CHROMIUM", "/usr/bin/chromium")
    for a in ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              f"--window-size={width},{height}", "--hide-scrollbars", "--force-device-scale-factor=1"]:
        opts.add_argument(a)
    return webdriver.Chrome(service=Service(os.environ.get("TEXBAKE_CHROMEDRIVER", "/usr/bin/chromedriver")),
                            options=opts)

"""texbake serve's page in headless Chromium: it loads, shows the previews,
a slider re-bakes them, a bad value shows the error at its JSON Pointer, an
edit of the file updates the page. What the page shows is checked against
the server's API (the preview's bytes, the overrides), which test_http.py
checks against the texbake program."""

import hashlib
import json
import time
import unittest

from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import WebDriverWait

from browser import chromium
from serve_util import Server


class Page(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.s = Server()
        cls.d = chromium()
        cls.wait = WebDriverWait(cls.d, 15)

    @classmethod
    def tearDownClass(cls):
        cls.d.quit()
        cls.s.stop()

    def setUp(self):
        self.d.get(self.s.url)
        self.wait.until(lambda d: d.execute_script(
            "const i = document.querySelector('img.preview'); return i && i.complete && i.naturalWidth > 0;"))

    def preview_hash(self):
        _, _, png = self.s.request("GET", "/api/outputs/shown.png")
        return hashlib.sha1(png).hexdigest()

    def event(self):
        return int(self.d.execute_script("return document.body.dataset.event || 0"))

    def test_the_page_loads_with_its_previews(self):
        self.assertEqual(self.d.title, "texbake serve")
        self.assertEqual(self.d.find_element(By.ID, "file").text, self.s.graph_path)
        sizes = self.d.execute_script(
            "return [...document.querySelectorAll('img.preview')].map(i => [i.dataset.file, i.naturalWidth, i.naturalHeight]);")
        self.assertEqual(sizes, [["shown.png", 256, 192], ["f.exr", 256, 192]])
        self.assertIn("texbake render", self.d.find_element(By.ID, "command").text)
        self.assertTrue(self.d.find_elements(By.CSS_SELECTOR, 'input[type=range][data-key="f.octaves"]'))
        self.assertTrue(self.d.find_elements(By.CSS_SELECTOR, 'input[type=color][data-key="checks.tex1"]'))
        self.assertTrue(self.d.find_elements(By.CSS_SELECTOR, 'select[data-key="checks.aamode"]'))

    def test_moving_a_slider_changes_the_preview(self):
        before_hash, before_event = self.preview_hash(), self.event()
        slider = self.d.find_element(By.CSS_SELECTOR, 'input[type=range][data-key="f.octaves"]')
        slider.send_keys(Keys.ARROW_LEFT, Keys.ARROW_LEFT, Keys.ARROW_LEFT)
        self.wait.until(lambda d: self.s.json("GET", "/api/graph")[1]["overrides"] == {"f.octaves": 3})
        self.wait.until(lambda d: self.event() > before_event and d.execute_script("return document.body.dataset.quick") == "false")
        self.s.settle()
        self.assertNotEqual(self.preview_hash(), before_hash)
        self.assertIn("--set f.octaves=3", self.d.find_element(By.ID, "command").text)
        src = self.d.execute_script("return document.querySelector('img.preview').src")
        self.assertIn("?e=", src)
        self.s.set({"f.octaves": None})

    def test_a_bad_value_shows_the_error_at_its_pointer(self):
        field = self.d.find_elements(By.CSS_SELECTOR, '[data-key="f.period"] input')[0]
        field.clear()
        field.send_keys("-1", Keys.TAB)
        self.wait.until(lambda d: d.find_element(By.ID, "error").is_displayed())
        self.assertEqual(self.d.find_element(By.ID, "error-where").text, "/nodes/f/period")
        bad = self.d.find_element(By.CSS_SELECTOR, "#graph .bad")
        self.assertEqual(bad.get_attribute("data-pointer"), "/nodes/f/period")
        self.assertIn('"period"', bad.text)
        _, g = self.s.json("GET", "/api/graph")
        self.assertEqual(g["overrides"], {})

    def test_an_edit_of_the_file_updates_the_page(self):
        with open(self.s.graph_path) as f:
            doc = json.load(f)
        doc["nodes"]["checks"]["tex2"] = 0.35
        before = self.event()
        with open(self.s.graph_path, "w") as f:
            json.dump(doc, f, indent=2)
        self.wait.until(lambda d: self.event() > before)
        self.wait.until(lambda d: d.find_element(By.CSS_SELECTOR, '[data-key="checks.tex2"]').get_attribute("value") == "0.35")
        doc["nodes"]["checks"]["tex2"] = 0.1
        with open(self.s.graph_path, "w") as f:
            json.dump(doc, f, indent=2)
        time.sleep(0.5)


if __name__ == "__main__":
    unittest.main()

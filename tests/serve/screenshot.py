#!/usr/bin/env python3
"""The picture of docs/serve.md: texbake serve on a graph, in headless
Chromium, once the full bake is shown. The status line's timing is set to a
fixed text, so that only fonts change the picture from machine to machine.

usage: python3 tests/serve/screenshot.py GRAPH OUT.png  (texbake on PATH, or TEXBAKE_EXE)
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from selenium.webdriver.support.ui import WebDriverWait  # noqa: E402

from browser import chromium  # noqa: E402
from serve_util import Server  # noqa: E402

graph, out = sys.argv[1], sys.argv[2]
s = Server(graph, name=os.path.basename(graph))
d = chromium(1200, 820)
try:
    d.get(s.url)
    WebDriverWait(d, 20).until(lambda d: d.execute_script(
        "return document.body.dataset.quick === 'false' && [...document.querySelectorAll('img.preview')]"
        ".every(i => i.complete && i.naturalWidth > 0);"))
    d.execute_script("document.getElementById('status').textContent = 'baked';"
                     "document.getElementById('file').textContent = arguments[0];", os.path.basename(graph))
    d.execute_script("document.getElementById('command').textContent = "
                     "document.getElementById('command').textContent.replace(arguments[0], arguments[1]);",
                     s.graph_path, os.path.basename(graph))
    d.save_screenshot(out)
finally:
    d.quit()
    s.stop()
print("wrote", out)

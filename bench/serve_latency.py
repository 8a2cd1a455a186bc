#!/usr/bin/env python3
"""texbake serve's latency: from POST /api/set to the new preview available.

For the README's first graph (data/examples/checker_plane_closedform.json)
at 512x384 (its own resolution), EDITS edits of checks.tex1, one at a time:
the time from sending the POST to the server-sent event of its quick
preview (a quarter-size bake) and of its full bake, and to the full
preview's PNG received. Medians and 90th percentiles.

usage: python3 bench/serve_latency.py [TEXBAKE_EXE] [EDITS]
"""

import http.client
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

exe = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "build", "texbake")
edits = int(sys.argv[2]) if len(sys.argv) > 2 else 40
graph = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "examples", "checker_plane_closedform.json")

with tempfile.TemporaryDirectory() as d:
    path = os.path.join(d, "g.json")
    with open(graph) as f, open(path, "w") as g:
        g.write(f.read())
    proc = subprocess.Popen([exe, "serve", path, "--port", "0"], stdout=subprocess.PIPE, text=True)
    url = proc.stdout.readline().strip()
    port = int(url.rsplit(":", 1)[1].strip("/"))
    host = {"Host": f"127.0.0.1:{port}"}
    time.sleep(1)
    events = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    events.request("GET", "/api/events", headers=host)
    stream = events.getresponse()

    def next_event():
        while True:
            line = stream.fp.readline()
            if line.startswith(b"data: "):
                return json.loads(line[6:])

    next_event()  # the current state
    api = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    quick, full, png = [], [], []
    for i in range(edits):
        t0 = time.perf_counter()
        api.request("POST", "/api/set", body=json.dumps({"checks.tex1": [0.5 + 0.01 * (i % 40), 0.9, 0.85]}),
                    headers=dict(host, **{"Content-Type": "application/json"}))
        gen = json.loads(api.getresponse().read())["generation"]
        while True:
            ev = next_event()
            if ev["generation"] != gen:
                continue
            if ev["quick"]:
                quick.append(time.perf_counter() - t0)
            else:
                full.append(time.perf_counter() - t0)
                break
        api.request("GET", "/api/outputs/checker_plane_closedform.png", headers=host)
        api.getresponse().read()
        png.append(time.perf_counter() - t0)
    proc.terminate()
    proc.wait()

def ms(v):
    v = sorted(v)
    return f"median {1000 * statistics.median(v):6.1f} ms   90% {1000 * v[int(0.9 * (len(v) - 1))]:6.1f} ms"

print(f"texbake serve, checker_plane_closedform.json at 512x384, {edits} edits, one at a time")
print(f"POST /api/set -> quick preview event : {ms(quick)}")
print(f"POST /api/set -> full preview event  : {ms(full)}")
print(f"POST /api/set -> full preview's PNG  : {ms(png)}")

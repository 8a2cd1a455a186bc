#!/usr/bin/env python3
"""texbake.bake() side by side with the program it wraps, in one run.

1. A 2048x2048 8-octave fbm on the bake grid, float EXR: texbake.bake()'s
   wall time (graph parse, compile, bake, the arrays; everything a script
   pays) against `texbake render --stats --json`'s evaluate time of the same
   graph (the bake alone: no start-up, no encode to a file), at one thread
   and at all cores; medians of RUNS interleaved runs.
2. Two Python threads each baking a 1024x1024 fbm on one thread at once,
   against the same two bakes one after the other: the speed-up from the
   GIL being released (2 cores: at most 2x).

usage: PYTHONPATH=build/python python3 bench/python_bake.py [TEXBAKE_EXE] [RUNS]
"""

import json
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time

import texbake

exe = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "build", "texbake")
runs = int(sys.argv[2]) if len(sys.argv) > 2 else 7


def fbm(size):
    return {"version": 1, "resolution": [size, size],
            "nodes": {"f": {"type": "fbm", "octaves": 8,
                            "mapping": {"type": "mapping", "kind": "solid", "transform": [{"scale": 16}]}}},
            "outputs": [{"node": "f", "file": "fbm.exr", "dtype": "float"}]}


def python_seconds(graph, threads):
    t0 = time.perf_counter()
    texbake.bake(graph, threads=threads)
    return time.perf_counter() - t0


def cli_seconds(path, outdir, threads):
    r = subprocess.run([exe, "render", path, "--outdir", outdir, "--threads", str(threads), "--stats", "--json", "-q"],
                       capture_output=True, text=True, check=True)
    return json.loads(r.stdout)["evaluate_s"]


print(f"texbake {texbake.__version__} ({texbake._texbake.isa()}), {os.cpu_count()} cores, {runs} runs each")
with tempfile.TemporaryDirectory() as d:
    graph = fbm(2048)
    path = os.path.join(d, "fbm.json")
    with open(path, "w") as f:
        json.dump(graph, f)
    for threads in (1, 0):
        py, cl = [], []
        for _ in range(runs):
            py.append(python_seconds(graph, threads))
            cl.append(cli_seconds(path, d, threads))
        p, c = statistics.median(py), statistics.median(cl)
        label = "1 thread " if threads == 1 else "all cores"
        print(f"2048² fbm, {label}: bake() {p:.3f} s   render --stats evaluate {c:.3f} s   ratio {p / c:.3f}")

    small = fbm(1024)
    serial, parallel = [], []
    for _ in range(runs):
        t0 = time.perf_counter()
        texbake.bake(small, threads=1)
        texbake.bake(small, threads=1)
        serial.append(time.perf_counter() - t0)
        ts = [threading.Thread(target=texbake.bake, args=(small,), kwargs={"threads": 1}) for _ in range(2)]
        t0 = time.perf_counter()
        for t in ts:
            t.start()
        for t in ts:
            t.join()
        parallel.append(time.perf_counter() - t0)
    s, p = statistics.median(serial), statistics.median(parallel)
    print(f"two 1024² bakes: one after the other {s:.3f} s   two Python threads at once {p:.3f} s   speed-up {s / p:.2f}x")

"""texbake serve's HTTP API and its refusals, against a server started on port 0.

Expected values come from the texbake program run separately: a preview
must hold the pixels `texbake render --format png` writes for that output
(decoded with OpenImageIO's Python binding), a probe what `texbake probe`
prints, a diff what `texbake diff --json` prints.
"""

import json
import os
import signal
import socket
import subprocess
import tempfile
import threading
import time
import unittest

import numpy as np
import OpenImageIO as oiio

from serve_util import EXE, GRAPH, Server


def pixels(data):
    """A PNG's pixels (uint8 H×W×C) through OpenImageIO."""
    with tempfile.NamedTemporaryFile(suffix=".png") as f:
        f.write(data)
        f.flush()
        inp = oiio.ImageInput.open(f.name)
        spec = inp.spec()
        p = np.asarray(inp.read_image(0, 0, 0, spec.nchannels, "uint8"))
        inp.close()
        return p.reshape(spec.height, spec.width, spec.nchannels)


def cli_png(graph_path, node_file, *sets):
    """The PNG `texbake render --format png` writes for the output `node_file`."""
    with tempfile.TemporaryDirectory() as d:
        args = [EXE, "render", graph_path, "--format", "png", "--outdir", d, "-q"]
        for s in sets:
            args += ["--set", s]
        subprocess.run(args, check=True)
        with open(os.path.join(d, os.path.splitext(node_file)[0] + ".png"), "rb") as f:
            return f.read()


class Api(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.s = Server()

    @classmethod
    def tearDownClass(cls):
        cls.s.stop()

    def test_page_and_assets(self):
        for path, kind in [("/", "text/html"), ("/app.js", "text/javascript"), ("/style.css", "text/css")]:
            status, headers, body = self.s.request("GET", path)
            self.assertEqual(status, 200, path)
            self.assertTrue(headers["Content-Type"].startswith(kind), headers)
            self.assertGreater(len(body), 100)
        _, _, html = self.s.request("GET", "/")
        self.assertNotIn(b"http", html.replace(b"http-equiv", b""), "the page loads nothing from the network")

    def test_graph(self):
        status, g = self.s.json("GET", "/api/graph")
        self.assertEqual(status, 200)
        self.assertEqual(g["graph"]["nodes"].keys(), GRAPH["nodes"].keys())
        self.assertEqual([o["file"] for o in g["outputs"]], ["shown.png", "f.exr"])
        self.assertTrue(g["command"].startswith("texbake render "))
        self.assertEqual({t["name"] for t in g["types"]}, {"solid", "fbm", "checkerboard", "uv", "mix"})

    def test_previews_are_the_programs_png(self):
        self.s.settle()
        for file in ["shown.png", "f.exr"]:
            status, headers, png = self.s.request("GET", "/api/outputs/" + file)
            self.assertEqual(status, 200)
            self.assertEqual(headers["Content-Type"], "image/png")
            self.assertTrue(np.array_equal(pixels(png), pixels(cli_png(self.s.graph_path, file))), file)

    def test_set_then_the_preview_is_the_programs_with_set(self):
        before = self.s.last_event()["event"]
        status, r = self.s.set({"checks.tex2": [0.7, 0.1, 0.1], "f.octaves": 3})
        self.assertEqual((status, r["ok"]), (200, True))
        self.s.wait_event(lambda e: e["event"] > before and e["generation"] >= r["generation"] and not e["quick"])
        _, _, png = self.s.request("GET", "/api/outputs/shown.png")
        expected = cli_png(self.s.graph_path, "shown.png", "checks.tex2=[0.7,0.1,0.1]", "f.octaves=3")
        self.assertTrue(np.array_equal(pixels(png), pixels(expected)))
        _, g = self.s.json("GET", "/api/graph")
        self.assertIn("--set 'checks.tex2=[0.7,0.1,0.1]'", g["command"])
        self.s.set({"checks.tex2": None, "f.octaves": None})  # null removes the overrides
        _, g = self.s.json("GET", "/api/graph")
        self.assertEqual(g["overrides"], {})

    def test_bad_sets_are_400_with_the_pointer(self):
        for edits, where in [({"checks.aamode": "closedfrm"}, "/nodes/checks/aamode"),
                             ({"f.octaves": 10 ** 9}, "/nodes/f/octaves"),
                             ({"f.period": [-1, 0, 0]}, "/nodes/f/period"),
                             ({"nosuch.x": 1}, "--set nosuch.x=1")]:
            status, r = self.s.set(edits)
            self.assertEqual(status, 400, edits)
            self.assertEqual(r["where"], where)
            self.assertIn("error", r)
        for body in ["not json", "[1, 2]", "{}"]:
            status, r = self.s.json("POST", "/api/set", body)
            self.assertEqual(status, 400, body)
        _, g = self.s.json("GET", "/api/graph")
        self.assertEqual(g["overrides"], {})  # nothing of a refused edit is kept

    def test_probe_is_the_programs(self):
        self.s.settle()
        status, p = self.s.json("GET", "/api/probe?node=shown&x=40&y=50")
        self.assertEqual(status, 200)
        r = subprocess.run([EXE, "probe", self.s.graph_path, "--node", "shown", "--pixel", "40,50"],
                           capture_output=True, text=True, check=True)
        self.assertEqual(p, json.loads(r.stdout))
        status, p = self.s.json("GET", "/api/probe?node=shown&x=4000&y=50")
        self.assertEqual(status, 400)
        status, p = self.s.json("GET", "/api/probe?node=shown")
        self.assertEqual(status, 400)

    def test_refusals(self):
        port = self.s.port
        # DNS rebinding: a foreign name for this address.
        for host in ["evil.example:%d" % port, "127.0.0.1", "localhost:1", ""]:
            status, _, _ = self.s.request("GET", "/api/graph", host=host)
            self.assertEqual(status, 403, host)
        for host in ["localhost:%d" % port, "127.0.0.1:%d" % port]:
            self.assertEqual(self.s.request("GET", "/api/graph", host=host)[0], 200)
        # No Host header at all (HTTP/1.0).
        with socket.create_connection((self.s.host, port)) as c:
            c.sendall(b"GET /api/graph HTTP/1.0\r\n\r\n")
            self.assertIn(b" 403 ", c.recv(100))
        # Bodies over 1 MiB.
        status, _, _ = self.s.request("POST", "/api/set", b"{" + b" " * (1 << 20) + b"}")
        self.assertEqual(status, 413)
        # Nothing a request names reaches the file system.
        for path in ["/../graph.json", "/%2e%2e/graph.json", "/api/outputs/../graph.json",
                     "/api/outputs/..%2Fgraph.json", "/api/outputs/%2e%2e%2f%2e%2e%2fetc%2fpasswd",
                     "/api/outputs//etc/passwd", "/graph.json", "/api/golden/graph.json", "/api/diff/shown.png",
                     "/etc/passwd", "/api/outputs/shown.png/../../graph.json"]:
            status, _, body = self.s.request("GET", path)
            self.assertIn(status, (400, 404), path)
            self.assertNotIn(b'"version"', body, path)
            self.assertNotIn(b"root:", body, path)
        self.assertEqual(self.s.request("DELETE", "/api/graph")[0] // 100, 4)

    def test_a_file_edit_is_picked_up_within_a_second(self):
        with open(self.s.graph_path) as f:
            doc = json.load(f)
        before = self.s.last_event()["event"]
        doc["nodes"]["checks"]["tex1"] = [0.2, 0.9, 0.2]
        t0 = time.monotonic()
        with open(self.s.graph_path, "w") as f:
            json.dump(doc, f)
        self.s.wait_event(lambda e: e["event"] > before, timeout=1.0)
        self.assertLess(time.monotonic() - t0, 1.0)
        _, g = self.s.json("GET", "/api/graph")
        self.assertEqual(g["graph"]["nodes"]["checks"]["tex1"], [0.2, 0.9, 0.2])
        # A broken file: the error, with its place, until it is fixed.
        with open(self.s.graph_path, "w") as f:
            f.write('{"version": 1,\n "nodes": }')
        ev = self.s.wait_event(lambda e: "error" in e, timeout=2)
        self.assertIn("JSON syntax error", ev["error"]["error"])
        with open(self.s.graph_path, "w") as f:
            json.dump(GRAPH, f)
        self.s.wait_event(lambda e: "error" not in e, timeout=2)

    def test_burst(self):
        # 8 clients, 200 requests, 20 edits among them: every response whole.
        before = self.s.rss_kib()
        errors = []
        lock = threading.Lock()

        def client(k):
            for i in range(25):
                try:
                    if i % 10 == 3:  # 8 clients x 2-3 = 20 edits
                        status, r = self.s.set({"f.roughness": 0.3 + 0.01 * (k * 25 + i) % 0.4})
                        assert status == 200 and r["ok"], r
                    elif i % 3 == 0:
                        status, _, png = self.s.request("GET", "/api/outputs/shown.png")
                        assert status == 200 and png[:8] == b"\x89PNG\r\n\x1a\n" and png.endswith(b"IEND\xaeB`\x82"), status
                    elif i % 3 == 1:
                        status, g = self.s.json("GET", "/api/graph")
                        assert status == 200 and "graph" in g
                    else:
                        status, p = self.s.json("GET", "/api/probe?node=f&x=%d&y=10" % (k * 25 + i))
                        assert status == 200 and "value" in p, p
                except Exception as e:  # noqa: BLE001 - collected and reported below
                    with lock:
                        errors.append(repr(e))

        threads = [threading.Thread(target=client, args=(k,)) for k in range(8)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        self.assertEqual(errors, [])
        self.assertEqual(self.s.request("GET", "/api/graph")[0], 200)  # still answering
        grown = self.s.rss_kib() - before
        self.assertLess(grown, 64 * 1024, f"RSS grew by {grown} KiB over the burst")
        self.s.set({"f.roughness": None})

    def test_event_streams_are_bounded(self):
        conns = []
        try:
            statuses = []
            for _ in range(8):
                c, r = self.s.events()
                conns.append(c)
                statuses.append(r.status)
            self.assertIn(503, statuses)
            self.assertEqual(statuses[0], 200)
        finally:
            for c in conns:
                c.close()
        time.sleep(2.5)  # the streams notice their closed connections at their next keep-alive
        self.assertEqual(self.s.request("GET", "/api/graph")[0], 200)

    def test_events_stream(self):
        c, r = self.s.events()
        self.assertEqual(r.status, 200)
        self.assertTrue(r.getheader("Content-Type").startswith("text/event-stream"))
        self.s.set({"f.octaves": 4})
        line = b""
        deadline = time.monotonic() + 5
        while not line.startswith(b"data: ") and time.monotonic() < deadline:
            line = r.fp.readline()
        c.close()
        ev = json.loads(line[6:])
        self.assertIn("generation", ev)
        self.s.set({"f.octaves": None})


class Save(unittest.TestCase):
    def test_save_writes_the_graph_with_its_overrides_in_the_files_order(self):
        s = Server()
        try:
            s.set({"checks.tex2": 0.4, "outputs.1.dtype": "float"})
            status, r = s.json("POST", "/api/save")
            self.assertEqual(status, 200)
            with open(s.graph_path) as f:
                saved = json.load(f)
            self.assertEqual(saved["nodes"]["checks"]["tex2"], 0.4)
            self.assertEqual(saved["outputs"][1]["dtype"], "float")
            self.assertEqual(list(saved["nodes"]), list(GRAPH["nodes"]))  # the file's order, not sorted
            self.assertEqual(os.listdir(s.dir), ["graph.json"])  # nothing else written there
            _, g = s.json("GET", "/api/graph")
            self.assertEqual(g["overrides"], {})
        finally:
            self.assertEqual(s.stop(signal.SIGINT), 0)


class Lifecycle(unittest.TestCase):
    def test_sigterm_stops_it_cleanly(self):
        s = Server()
        t0 = time.monotonic()
        self.assertEqual(s.stop(signal.SIGTERM), 0)
        self.assertLess(time.monotonic() - t0, 3)

    def test_bad_command_lines(self):
        for args, code in [(["serve"], 2), (["serve", "/nonexistent.json", "--port", "0"], 1),
                           (["serve", "x.json", "--port", "70000"], 2), (["serve", "-", "--port", "0"], 1)]:
            r = subprocess.run([EXE, *args], capture_output=True, text=True, timeout=10, stdin=subprocess.DEVNULL)
            self.assertEqual(r.returncode, code, (args, r.stderr))
            self.assertTrue(r.stderr.startswith("texbake: error: "), r.stderr)
            self.assertEqual(r.stdout, "")

    def test_a_port_in_use(self):
        s = Server()
        try:
            r = subprocess.run([EXE, "serve", s.graph_path, "--port", str(s.port)], capture_output=True, text=True,
                               timeout=10)
            self.assertEqual(r.returncode, 1)
            self.assertIn("--port 0 picks a free port", r.stderr)
        finally:
            s.stop()

    def test_a_public_host_warns(self):
        s = Server(extra=["--host", "0.0.0.0"])
        try:
            self.assertEqual(s.request("GET", "/api/graph", host=f"0.0.0.0:{s.port}")[0], 200)
        finally:
            s.proc.send_signal(signal.SIGTERM)
            s.proc.wait(10)
            err = s.proc.stderr.read()
            s.stop()
        self.assertIn("reachable from other machines", err)


class Golden(unittest.TestCase):
    def test_diff_against_golden_images(self):
        with tempfile.TemporaryDirectory() as golden:
            s = Server(extra=[])
            try:
                subprocess.run([EXE, "render", s.graph_path, "--format", "png", "--outdir", golden, "-q"], check=True)
            finally:
                s.stop()
            s = Server(extra=["--golden", golden])
            try:
                status, d = s.json("GET", "/api/diff/shown.png")
                self.assertEqual((status, d["result"]), (200, "PASS"))
                before = s.last_event()["event"]
                s.set({"checks.tex2": 0.9})
                s.wait_event(lambda e: e["event"] > before and not e["quick"])
                status, d = s.json("GET", "/api/diff/shown.png")
                self.assertEqual(d["result"], "FAILURE")
                status, _, png = s.request("GET", "/api/golden/f.exr")
                self.assertEqual(status, 200)
                with open(os.path.join(golden, "f.png"), "rb") as f:
                    self.assertEqual(png, f.read())
            finally:
                s.stop()


if __name__ == "__main__":
    unittest.main()

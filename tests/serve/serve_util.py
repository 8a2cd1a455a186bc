"""Starting and talking to `texbake serve` for the tests (test_http.py, test_page.py)."""

import http.client
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time
import urllib.parse

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
EXE = os.environ.get("TEXBAKE_EXE") or shutil.which("texbake") or os.path.join(ROOT, "build", "texbake")

GRAPH = {
    "version": 1,
    "resolution": [256, 192],
    "nodes": {
        "space": {"type": "mapping", "kind": "solid", "transform": [{"scale": 6}]},
        "f": {"type": "fbm", "mapping": "space", "octaves": 6, "roughness": 0.5, "period": [0, 0, 0]},
        "checks": {"type": "checkerboard", "aamode": "closedform", "tex1": [0.9, 0.8, 0.2], "tex2": 0.1,
                   "mapping": {"type": "mapping", "kind": "uv", "uscale": 8, "vscale": 6}},
        "shown": {"type": "mix", "tex1": "checks", "tex2": [0.1, 0.2, 0.6], "amount": "f"},
    },
    "outputs": [{"node": "shown", "file": "shown.png"}, {"node": "f", "file": "f.exr", "dtype": "half"}],
}


class Server:
    """`texbake serve` on a free port over a copy of GRAPH in a scratch folder."""

    def __init__(self, graph=None, extra=(), name="graph.json"):
        self.dir = tempfile.mkdtemp(prefix="texbake-serve-test-")
        self.graph_path = os.path.join(self.dir, name)
        if isinstance(graph, str):  # a graph file: copied
            shutil.copy(graph, self.graph_path)
        else:
            with open(self.graph_path, "w") as f:
                json.dump(graph or GRAPH, f, indent=2)
        self.proc = subprocess.Popen([EXE, "serve", self.graph_path, "--port", "0", *extra],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.url = self.proc.stdout.readline().strip()
        if not self.url.startswith("http://"):
            raise AssertionError("serve did not print its URL: " + self.url + self.proc.stderr.read())
        parsed = urllib.parse.urlparse(self.url)
        self.host, self.port = parsed.hostname, parsed.port
        self.wait_event(lambda e: not e.get("quick"), timeout=20)  # the first full bake

    def request(self, method, path, body=None, headers=None, host=None):
        """(status, headers, body bytes); Host is ours unless given."""
        c = http.client.HTTPConnection(self.host, self.port, timeout=20)
        h = {"Host": host if host is not None else f"127.0.0.1:{self.port}"}
        h.update(headers or {})
        c.putrequest(method, path, skip_host=True, skip_accept_encoding=True)
        for k, v in h.items():
            c.putheader(k, v)
        data = body.encode() if isinstance(body, str) else body
        if data is None and method == "POST":
            data = b""
        if data is not None:
            c.putheader("Content-Length", str(len(data)))
        c.endheaders(data)
        r = c.getresponse()
        out = (r.status, dict(r.getheaders()), r.read())
        c.close()
        return out

    def json(self, method, path, body=None, **kw):
        status, _, data = self.request(method, path, body, **kw)
        return status, json.loads(data)

    def set(self, edits):
        return self.json("POST", "/api/set", json.dumps(edits))

    def events(self):
        """A connection reading /api/events; next_event(conn) reads one."""
        c = http.client.HTTPConnection(self.host, self.port, timeout=20)
        c.request("GET", "/api/events", headers={"Host": f"127.0.0.1:{self.port}"})
        r = c.getresponse()
        return c, r

    def wait_event(self, predicate, timeout=10, after=None):
        """The first event (read from a fresh stream, or from `after`'s) that
        satisfies `predicate`, polling /api/graph's generation as well."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            ev = self.last_event()
            if ev and predicate(ev):
                return ev
            time.sleep(0.02)
        raise AssertionError("no such event within %.1f s (last: %r)" % (timeout, self.last_event()))

    def settle(self, timeout=20):
        """Waits for the full bake of the latest change; returns its event."""
        _, g = self.json("GET", "/api/graph")
        return self.wait_event(lambda e: e["generation"] >= g["generation"] and not e["quick"], timeout)

    def last_event(self):
        """The latest bake event, read from a fresh event stream's first message
        (the server sends the latest bake to a stream opened after it: here,
        we ask /api/graph for the generation and compare)."""
        status, g = self.json("GET", "/api/graph")
        return g.get("last_event")

    def rss_kib(self):
        with open(f"/proc/{self.proc.pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
        return 0

    def stop(self, sig=signal.SIGTERM):
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.proc.stdout.close()
        self.proc.stderr.close()
        shutil.rmtree(self.dir, ignore_errors=True)
        return self.proc.returncode

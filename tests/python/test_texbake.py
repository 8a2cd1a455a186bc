"""The Python module against the command line and against independent readers.

Expected values come from elsewhere than the module: the texbake program's
own files (render --format exr --dtype float --encoding linear), read back
with OpenImageIO's Python binding (Debian's python3-openimageio, not
texbake's reader); `texbake probe`, `texbake nodes --json` and `texbake diff
--json` as the program prints them; and the same image once as a file and
once as a numpy array. Run by CTest with TEXBAKE_EXE (the program) and
PYTHONPATH=build/python; `python3 -m unittest` in tests/python likewise.
"""

import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import numpy as np
import OpenImageIO as oiio

import texbake

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
EXE = os.environ.get("TEXBAKE_EXE", os.path.join(ROOT, "build", "texbake"))
EXAMPLES = os.path.join(ROOT, "data", "examples")


def cli(*args, check=True):
    r = subprocess.run([EXE, *args], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"texbake {' '.join(args)}: exit {r.returncode}: {r.stderr}")
    return r


def load(path):
    with open(path) as f:
        return json.load(f)


def save(doc, path):
    with open(path, "w") as f:
        json.dump(doc, f)


def read_exr(path):
    """(array (H, W, C) float32, channel names) through OpenImageIO."""
    inp = oiio.ImageInput.open(path)
    assert inp, oiio.geterror()
    spec = inp.spec()
    pixels = inp.read_image(0, 0, 0, spec.nchannels, "float")
    inp.close()
    return np.asarray(pixels, dtype=np.float32).reshape(spec.height, spec.width, spec.nchannels), list(spec.channelnames)


def same_bits(test, array, names, path):
    """`array` (with its channel names) equals the EXR at `path` bit for bit,
    channel by channel by name (OpenEXR stores channels sorted by name)."""
    ref, ref_names = read_exr(path)
    test.assertEqual(sorted(names), sorted(ref_names), path)
    test.assertEqual(array.shape[:2], ref.shape[:2], path)
    for i, n in enumerate(names):
        a = array[:, :, i].view(np.uint32)
        b = np.ascontiguousarray(ref[:, :, ref_names.index(n)]).view(np.uint32)
        test.assertTrue(np.array_equal(a, b), f"{path}: channel {n} differs")


SMALL = {
    "version": 1,
    "resolution": [96, 64],
    "nodes": {
        "checks": {"type": "checkerboard", "aamode": "closedform", "tex1": [0.9, 0.8, 0.1], "tex2": 0.05},
        "n": {"type": "fbm", "octaves": 5},
    },
    "outputs": [{"node": "checks", "file": "checks.png"}, {"node": "n", "file": "n.exr", "dtype": "half"}],
}


def rss_kib():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise AssertionError("no VmRSS")


class Arrays(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def cli_exr(self, graph_path, *extra):
        out = os.path.join(self.dir, "cli")
        cli("render", graph_path, "--format", "exr", "--dtype", "float", "--encoding", "linear", "--outdir", out,
            "-q", *extra)
        return out

    def test_examples_equal_the_programs_float_exr(self):
        # Plane, sphere, cylinder, an image, noise, supersampling: each output bit for bit.
        for name in ["checker_plane_supersample", "marble_sphere", "image_sphere", "wood_cylinder", "fbm_seeds",
                     "windy_plane", "stripes_rings"]:
            with self.subTest(name=name):
                path = os.path.join(EXAMPLES, name + ".json")
                out = self.cli_exr(path, "--res", "128x96")
                baked = texbake.bake(path, res=(128, 96))
                doc = load(path)
                self.assertEqual(list(baked), [o["file"] for o in doc["outputs"]])
                for file, array in baked.items():
                    self.assertEqual(array.dtype, np.float32)
                    self.assertEqual(array.ndim, 3)
                    exr = os.path.join(out, os.path.splitext(file)[0] + ".exr")
                    same_bits(self, array, baked.channels[file], exr)

    def test_packed_and_layered_outputs(self):
        # engine_maps without its .tx (whose .exr would clash with the albedo's).
        doc = load(os.path.join(EXAMPLES, "engine_maps.json"))
        doc["outputs"] = [o for o in doc["outputs"] if not o["file"].endswith(".tx")]
        path = os.path.join(self.dir, "engine.json")
        save(doc, path)
        out = self.cli_exr(path, "--res", "64x64")
        baked = texbake.bake(path, res="64x64")
        self.assertEqual(baked.channels["engine_orm.png"], ["R", "G", "B"])
        self.assertEqual(len(baked.channels["engine_layers.exr"]), 7)  # height, normal.RGB, albedo.RGB
        for file, array in baked.items():
            self.assertEqual(array.shape[2], len(baked.channels[file]))
            same_bits(self, array, baked.channels[file], os.path.join(out, os.path.splitext(file)[0] + ".exr"))

    def test_a_dict_json_text_and_a_path_give_the_same_arrays(self):
        path = os.path.join(self.dir, "small.json")
        save(SMALL, path)
        a = texbake.bake(SMALL)
        b = texbake.bake(json.dumps(SMALL))
        c = texbake.bake(path)
        from pathlib import Path
        d = texbake.bake(Path(path))
        for k in a:
            for other in (b, c, d):
                self.assertTrue(np.array_equal(a[k].view(np.uint32), other[k].view(np.uint32)))

    def test_set_equals_the_programs_set(self):
        path = os.path.join(self.dir, "small.json")
        save(SMALL, path)
        out = self.cli_exr(path, "--set", "checks.tex2=[0.2,0.3,0.9]", "--set", "n.octaves=2")
        for sets in ({"checks.tex2": [0.2, 0.3, 0.9], "n.octaves": 2}, ["checks.tex2=[0.2,0.3,0.9]", "n.octaves=2"],
                     {"checks.tex2": np.array([0.2, 0.3, 0.9]), "n.octaves": np.int64(2)}):
            baked = texbake.bake(path, set=sets)
            for file, array in baked.items():
                same_bits(self, array, baked.channels[file], os.path.join(out, os.path.splitext(file)[0] + ".exr"))

    def test_node_region_reference_and_threads(self):
        path = os.path.join(EXAMPLES, "checker_plane_closedform.json")
        out = os.path.join(self.dir, "node.exr")
        cli("render", path, "--node", "checks", "-o", out, "--dtype", "float", "--encoding", "linear",
            "--region", "10,20,90,60", "--res", "128x96", "-q")
        baked = texbake.bake(path, node="checks", region=(10, 20, 90, 60), res=(128, 96))
        self.assertEqual(list(baked), ["checker_plane_closedform.png"])  # the file render --node writes
        arr = baked["checker_plane_closedform.png"]
        self.assertEqual(arr.shape, (40, 80, 3))
        same_bits(self, arr, baked.channels["checker_plane_closedform.png"], out)
        ref = os.path.join(self.dir, "ref.exr")
        cli("render", path, "--node", "checks", "-o", ref, "--dtype", "float", "--reference", "--spp", "4",
            "--res", "64x48", "-q")
        baked = texbake.bake(path, node="checks", reference=True, spp=4, res=(64, 48))
        same_bits(self, baked["checker_plane_closedform.png"], ["R", "G", "B"], ref)
        one = texbake.bake(path, res=(64, 48), threads=1)["checker_plane_closedform.png"]
        two = texbake.bake(path, res=(64, 48), threads=2)["checker_plane_closedform.png"]
        self.assertTrue(np.array_equal(one.view(np.uint32), two.view(np.uint32)))

    def test_no_file_is_written_and_the_array_owns_its_pixels(self):
        before = set(os.listdir(os.getcwd()))
        baked = texbake.bake(SMALL)
        self.assertEqual(set(os.listdir(os.getcwd())), before)
        a = baked["checks.png"]
        self.assertIsNotNone(a.base)  # the bake's buffer, not a copy
        self.assertTrue(a.flags.c_contiguous and a.flags.writeable)
        del baked
        self.assertEqual(float(a[0, 0, 0]), float(a[0, 0, 0]))  # still readable

    def test_render_writes_the_programs_bytes(self):
        path = os.path.join(EXAMPLES, "engine_maps.json")
        out_cli = os.path.join(self.dir, "cli")
        out_py = os.path.join(self.dir, "py")
        env = dict(os.environ, SOURCE_DATE_EPOCH="0")
        subprocess.run([EXE, "render", path, "--res", "64x64", "--outdir", out_cli, "-q"], env=env, check=True)
        old = os.environ.get("SOURCE_DATE_EPOCH")
        os.environ["SOURCE_DATE_EPOCH"] = "0"
        try:
            written = texbake.render(path, out_py, res=(64, 64))
        finally:
            if old is None:
                del os.environ["SOURCE_DATE_EPOCH"]
            else:
                os.environ["SOURCE_DATE_EPOCH"] = old
        self.assertEqual(sorted(os.path.basename(p) for p in written), sorted(os.listdir(out_cli)))
        for p in written:
            with open(p, "rb") as a, open(os.path.join(out_cli, os.path.basename(p)), "rb") as b:
                self.assertEqual(a.read(), b.read(), p)


class Images(unittest.TestCase):
    def test_a_numpy_array_reads_as_the_same_image_file(self):
        png = os.path.join(ROOT, "data", "images", "checker.png")
        inp = oiio.ImageInput.open(png)
        spec = inp.spec()
        pixels = np.asarray(inp.read_image(0, 0, 0, spec.nchannels, "uint8"), dtype=np.uint8)
        inp.close()
        pixels = pixels.reshape(spec.height, spec.width, spec.nchannels)
        for filt in ["point", "bilinear", "trilinear", "ewa"]:
            with self.subTest(filter=filt):
                node = {"type": "image", "filter": filt,
                        "mapping": {"type": "mapping", "kind": "uv", "uscale": 3, "vscale": 2}}
                g = {"version": 1, "resolution": [80, 60],
                     "camera": {"type": "perspective", "eye": [0, 0, 1], "look_at": [0, 8, 0.3], "up": [0, 0, 1],
                                "fov": 50},
                     "nodes": {"img": dict(node, filename=png)}, "outputs": [{"node": "img", "file": "a.png"}]}
                from_file = texbake.bake(g)["a.png"]
                g["nodes"]["img"] = dict(node, array=pixels)
                from_array = texbake.bake(g)["a.png"]
                self.assertTrue(np.array_equal(from_file.view(np.uint32), from_array.view(np.uint32)))

    def test_a_float_array_is_linear_as_a_float_exr(self):
        rng = np.random.default_rng(7)
        pixels = rng.random((33, 47, 3), dtype=np.float32)
        with tempfile.TemporaryDirectory() as d:
            exr = os.path.join(d, "r.exr")
            out = oiio.ImageOutput.create(exr)
            out.open(exr, oiio.ImageSpec(47, 33, 3, "float"))
            out.write_image(pixels)
            out.close()
            g = {"version": 1, "resolution": [50, 40], "nodes": {"img": {"type": "image", "filename": exr,
                                                                        "filter": "bilinear"}},
                 "outputs": [{"node": "img", "file": "a.exr"}]}
            from_file = texbake.bake(g)["a.exr"]
        g["nodes"]["img"] = {"type": "image", "array": pixels, "filter": "bilinear"}
        from_array = texbake.bake(g)["a.exr"]
        self.assertTrue(np.array_equal(from_file.view(np.uint32), from_array.view(np.uint32)))
        # 2D arrays are grey, float64 converted to float32.
        g["nodes"]["img"] = {"type": "image", "array": pixels[:, :, 0].astype(np.float64), "filter": "bilinear"}
        self.assertEqual(texbake.bake(g)["a.exr"].shape, (40, 50, 1))

    def test_bad_arrays(self):
        g = {"version": 1, "resolution": [8, 8], "nodes": {"img": {"type": "image", "array": np.zeros((4,))}},
             "outputs": [{"node": "img", "file": "a.png"}]}
        with self.assertRaisesRegex(ValueError, "2D .* or 3D"):
            texbake.bake(g)
        g["nodes"]["img"]["array"] = np.zeros((4, 4), dtype=np.complex64)
        with self.assertRaisesRegex(TypeError, "uint8, uint16 or float"):
            texbake.bake(g)
        g["nodes"]["img"] = {"type": "image", "array": "nothing"}
        with self.assertRaises(texbake.Error) as e:
            texbake.bake(g)
        self.assertEqual(e.exception.where, "/nodes/img/array")
        g["nodes"]["img"] = {"type": "image", "array": np.zeros((4, 4)), "filename": "x.png"}
        with self.assertRaisesRegex(texbake.Error, "not both"):
            texbake.bake(g)


class Errors(unittest.TestCase):
    def test_texbake_errors_carry_where_and_file(self):
        bad = json.loads(json.dumps(SMALL))
        bad["nodes"]["checks"]["aamode"] = "closedfrm"
        with self.assertRaises(texbake.Error) as e:
            texbake.bake(bad)
        self.assertEqual(e.exception.where, "/nodes/checks/aamode")
        self.assertIsNone(e.exception.file)
        self.assertIn('did you mean "closedform"', str(e.exception))
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "bad.json")
            save(bad, path)
            with self.assertRaises(texbake.Error) as e:
                texbake.bake(path)
            self.assertEqual((e.exception.file, e.exception.where), (path, "/nodes/checks/aamode"))
            # The program prints the same message.
            self.assertEqual(cli("render", path, check=False).stderr, "texbake: error: " + str(e.exception) + "\n")
            with open(path, "w") as f:
                f.write('{"version": 1,\n  "nodes": }')
            with self.assertRaises(texbake.Error) as e:
                texbake.bake(path)
            self.assertEqual((e.exception.file, e.exception.where), (path, "2:12"))
        with self.assertRaises(texbake.Error) as e:
            texbake.bake(SMALL, set={"checks.nothing": 1})
        self.assertEqual(e.exception.where, "/nodes/checks/nothing")
        with self.assertRaises(texbake.Error):
            texbake.bake("/nonexistent/graph.json")
        with self.assertRaises(texbake.Error) as e:
            texbake.bake(SMALL, region=(0, 0, 500, 10))
        # The library names the keyword, not render's flag (--region).
        self.assertEqual(e.exception.where, "region")
        self.assertTrue(str(e.exception).startswith("region: the region must lie inside"), str(e.exception))
        self.assertTrue(issubclass(texbake.Error, Exception))

    def test_bad_arguments_raise_type_and_value_errors(self):
        for kwargs, error in [({"res": "abc"}, ValueError), ({"res": (0, 4)}, ValueError), ({"res": 5}, TypeError),
                              ({"threads": -1}, ValueError), ({"threads": "2"}, TypeError), ({"spp": 0}, ValueError),
                              ({"region": (5, 5, 1, 1)}, ValueError), ({"region": "0,0,1,1"}, TypeError),
                              ({"set": "a.b=1"}, TypeError), ({"node": 3}, TypeError)]:
            with self.subTest(kwargs=kwargs):
                with self.assertRaises(error):
                    texbake.bake(SMALL, **kwargs)
        with self.assertRaises(TypeError):
            texbake.bake(42)
        with self.assertRaises(ValueError):
            texbake.bake({"version": 1, "nodes": {"c": {"type": "constant", "value": float("nan")}}})
        with self.assertRaises(TypeError):
            texbake.probe(SMALL, "checks")

    def test_limits_apply(self):
        self.assertEqual(texbake.limits()["nodes"], 100000)
        texbake.set_limit("nodes=1")
        try:
            with self.assertRaisesRegex(texbake.Error, "limit"):
                texbake.bake(SMALL)
        finally:
            texbake.set_limit("nodes=100000")
        with self.assertRaises(texbake.Error):
            texbake.set_limit("octopus=3")


class Commands(unittest.TestCase):
    def test_probe_is_the_programs(self):
        path = os.path.join(EXAMPLES, "marble_sphere.json")
        doc = load(path)
        node = doc["outputs"][0]["node"]
        expected = json.loads(cli("probe", path, "--node", node, "--pixel", "100,90").stdout)
        self.assertEqual(texbake.probe(path, node, (100, 90)), expected)
        bake_grid = os.path.join(EXAMPLES, "dots_bake.json")
        expected = json.loads(cli("probe", bake_grid, "--uv", "0.25,0.75").stdout)
        self.assertEqual(texbake.probe(bake_grid, uv=(0.25, 0.75)), expected)

    def test_nodes_is_the_programs(self):
        self.assertEqual(texbake.nodes(), json.loads(cli("nodes", "--json").stdout))

    def test_diff_is_the_programs(self):
        with tempfile.TemporaryDirectory() as d:
            a, b = os.path.join(d, "a.exr"), os.path.join(d, "b.exr")
            path = os.path.join(EXAMPLES, "checker_plane_none.json")
            cli("render", path, "--res", "64x48", "-o", a)
            cli("render", path, "--res", "64x48", "-o", b, "--set", "checks.tex1=[0.8,0.8,0.8]")
            for args, kwargs in [((), {}), (("--fail", "0.2", "--warn", "0.05"), {"fail": 0.2, "warn": 0.05}),
                                 (("--allowfailures", "100000"), {"allowfailures": 100000})]:
                r = cli("diff", a, b, "--json", *args, check=False)
                self.assertEqual(texbake.diff(a, b, **kwargs), json.loads(r.stdout))
            with self.assertRaises(texbake.Error):
                texbake.diff(a, os.path.join(d, "missing.png"))

    def test_import_pbrt_is_the_programs(self):
        scene = os.path.join(ROOT, "data", "pbrt", "materials.pbrt")
        for args, kwargs in [((), {}), (("--all", "--res", "64x32"), {"all": True, "res": (64, 32)})]:
            expected = json.loads(cli("import-pbrt", scene, *args).stdout)
            graph = texbake.import_pbrt(scene, **kwargs)
            self.assertEqual(graph, expected)
        baked = texbake.bake(texbake.import_pbrt(scene, res=(32, 32)))
        self.assertTrue(all(a.shape[:2] == (32, 32) for a in baked.values()))
        with self.assertRaises(texbake.Error) as e:
            texbake.import_pbrt(scene, materials=["no such material"])
        with self.assertRaises(ValueError):
            texbake.import_pbrt(scene, pbrt_version=5)

    def test_version(self):
        self.assertEqual("texbake " + texbake.__version__, cli("--version").stdout.split(" (")[0])


class Behaviour(unittest.TestCase):
    BIG = {"version": 1, "resolution": [1024, 1024],
           "nodes": {"n": {"type": "fbm", "octaves": 8,
                           "mapping": {"type": "mapping", "kind": "solid", "transform": [{"scale": 9}]}},
                     "ss": {"type": "antialias", "tex": "n", "strata": 4}},
           "outputs": [{"node": "ss", "file": "n.exr"}]}

    def test_the_gil_is_released_while_baking(self):
        # While one thread bakes, this one runs Python: with the GIL held it
        # could not count until the bake ended.
        done = threading.Event()
        errors = []

        def work():
            try:
                texbake.bake(self.BIG, threads=1)
            except Exception as e:  # reported below, not lost in the thread
                errors.append(e)
            done.set()

        t = threading.Thread(target=work)
        t.start()
        time.sleep(0.05)
        count, t0 = 0, time.monotonic()
        while time.monotonic() - t0 < 0.2:
            count += 1
        counted_during_bake = not done.is_set()
        t.join()
        self.assertEqual(errors, [])
        self.assertTrue(counted_during_bake, "the bake ended before this thread could count (too small a bake?)")
        self.assertGreater(count, 1000)

    def test_ctrl_c_stops_a_bake_within_half_a_second(self):
        child = subprocess.Popen(
            [sys.executable, "-c", "import json, sys, time, texbake\n"
             "g = json.loads(sys.argv[1]); g['resolution'] = [2048, 2048]; g['nodes']['ss']['strata'] = 8\n"
             "print('baking', flush=True)\n"
             "try:\n    texbake.bake(g, threads=1)\n    print('finished')\n"
             "except KeyboardInterrupt:\n    print('interrupted', flush=True)\n",
             json.dumps(self.BIG)], stdout=subprocess.PIPE, text=True, env=os.environ)
        self.assertEqual(child.stdout.readline().strip(), "baking")
        # Well into the bake (~15 s of 64² tiles of 15 ms each), even on a loaded machine.
        time.sleep(1.0)
        t0 = time.monotonic()
        child.send_signal(signal.SIGINT)
        line = child.stdout.readline().strip()
        elapsed = time.monotonic() - t0
        child.wait(10)
        child.stdout.close()
        self.assertEqual(line, "interrupted")
        # Under qemu-user (scripts/arm64-check.sh) everything runs several
        # times slower, the tile and the signal's way back alike: 0.51 s was
        # seen there once; the bound is 0.5 s natively, 2 s emulated.
        self.assertLess(elapsed, 2.0 if os.environ.get("TEXBAKE_EMULATED") else 0.5)

    @unittest.skipIf(os.environ.get("TEXBAKE_EMULATED"),
                     "under qemu-user the process's RSS grows with the emulator's own per-thread memory "
                     "(scripts/arm64-check.sh): the x86-64 run holds the module to this")
    def test_no_leak_over_a_thousand_bakes(self):
        g = json.loads(json.dumps(SMALL))
        g["resolution"] = [64, 64]
        for _ in range(100):
            texbake.bake(g, threads=1)
        at100 = rss_kib()
        for _ in range(900):
            texbake.bake(g, threads=1)
        grown = rss_kib() - at100
        # A leak of one bake's arrays (64·64·4 floats·2 outputs = 64 KiB) would
        # add 56 MiB over 900 bakes.
        self.assertLess(grown, 2048, f"RSS grew by {grown} KiB from bake 100 to 1000")


if __name__ == "__main__":
    unittest.main()

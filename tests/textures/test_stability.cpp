// The numerical-stability suite: every hard case is its own test, asserting a
// finite result (or the documented error) and, where a value is known, the value.

#include <doctest/doctest.h>

#include <OpenImageIO/imageio.h>

#include "helpers.h"
#include "texbake/error.h"

using namespace texbake;
namespace fs = std::filesystem;

namespace {

/// Bakes the graph as float and checks every value is finite.
std::vector<float> finiteBake(const std::string& graph, bool reference = false) {
    auto v = testing::bakeFloat(graph, reference, 4);
    size_t bad = 0;
    for (float x : v) bad += !std::isfinite(x);
    CHECK_MESSAGE(bad == 0, bad << " non-finite values");
    return v;
}

std::string plane(const std::string& nodes, const std::string& out, const std::string& extra = "") {
    return R"({"version": 1, "resolution": [48, 36], )" + extra + R"( "nodes": )" + nodes +
           R"(, "outputs": [{"node": ")" + out + R"(", "file": "o.exr", "dtype": "float"}]})";
}

const std::string kHorizonCamera =
    R"("camera": {"type": "perspective", "eye": [0, 0, 0.01], "look_at": [0, 100, 0.0], "up": [0, 0, 1], "fov": 60},)";

const char* kAllTextures[] = {
    R"({"type": "checkerboard", "aamode": "closedform"})",
    R"({"type": "checkerboard", "aamode": "supersample", "strata": 2})",
    R"({"type": "checkerboard", "dimension": 3})",
    R"({"type": "dots"})",
    R"({"type": "stripes"})",
    R"({"type": "rings"})",
    R"({"type": "wood"})",
    R"({"type": "noise"})",
    R"({"type": "fbm"})",
    R"({"type": "wrinkled"})",
    R"({"type": "windy"})",
    R"({"type": "marble"})",
    R"({"type": "bilerp"})",
    R"({"type": "uv"})",
    R"({"type": "antialias", "tex": {"type": "checkerboard"}, "strata": 3, "feature": 0.01, "threshold": 0.01})",
    R"({"type": "antialias", "tex": {"type": "fbm"}, "strata": 2, "inside": "point"})",
};

}  // namespace

TEST_CASE("stability: huge finite positions (a camera 1e15 away, translations of 1e300)") {
    for (const char* t : kAllTextures) {
        INFO(t);
        finiteBake(plane(std::string(R"({"t": )") + t + "}", "t",
                         R"("camera": {"type": "perspective", "eye": [1e15, -1e15, 3], "look_at": [1e15, -999999999999990, 0], "up": [0, 0, 1], "fov": 40},)"));
    }
    for (const char* n : {"noise", "fbm", "marble", "wood", "rings"})
        finiteBake(plane(std::string(R"({"t": {"type": ")") + n +
                             R"(", "mapping": {"type": "mapping", "kind": "solid", "transform": [{"translate": [1e300, -1e300, 1e300]}]}}})",
                         "t"));
    // The solid checkerboard's rows walk cell faces: far out, where a double's
    // spacing nears a cell (2⁴⁰, 10¹⁶) or exceeds it, with footprints long
    // enough to cross faces (the horizon camera), it must finish and be finite.
    for (const char* tr : {"[1099511627776.3, -1099511627775.6, 0.5]", "[1e16, 1e16, 3e15]", "[1e300, -1e300, 1e300]"}) {
        INFO("translate " << tr);
        finiteBake(plane(std::string(R"({"t": {"type": "checkerboard", "dimension": 3, "mapping": {"type": "mapping", "kind": "solid", "transform": [{"translate": )") +
                             tr + "}]}}}",
                         "t", kHorizonCamera));
    }
}

TEST_CASE("stability: non-finite numbers in the graph are errors, not NaN images") {
    CHECK_THROWS_WITH_AS(testing::graphFromText(R"({"version": 1, "nodes": {"a": {"type": "constant", "value": 1e400}}})"),
                         "test.json: JSON error: number overflow parsing '1e400' (numbers must be finite)", Error);
    // A product beyond float's range is computed, not rejected: it saturates
    // at float's largest (3.4028235e38, std::numeric_limits<float>::max()) in
    // float files, as it clamps to 1 in integer ones (docs/format.md,
    // numerical behaviour).
    auto v = testing::bakeFloat(plane(R"({"a": {"type": "scale", "tex1": 1e30, "tex2": 1e30}})", "a"));
    CHECK(v[0] == std::numeric_limits<float>::max());
    v = testing::bakeFloat(plane(R"({"a": {"type": "scale", "tex1": -1e30, "tex2": 1e30}})", "a"));
    CHECK(v[0] == -std::numeric_limits<float>::max());
    // In a half file (EXR's default dtype) it saturates at half's largest,
    // 65504, where Imath's conversion would write infinity: read back by
    // OpenImageIO.
    const fs::path dir = testing::scratchDir("halfsat");
    const fs::path graph = dir / "g.json";
    std::ofstream(graph) << R"({"version": 1, "resolution": [4, 2], "nodes": {"a": {"type": "scale", "tex1": 1e30, "tex2": 1e30}, "b": {"type": "scale", "tex1": -1e30, "tex2": 1e30}, "c": {"type": "constant", "value": 70000}}, "outputs": [{"node": "a", "file": "a.exr"}, {"node": "b", "file": "b.exr"}, {"node": "c", "file": "c.exr"}]})";
    auto r = testing::runInProcess("render " + graph.string() + " --outdir " + dir.string() + " --quiet");
    REQUIRE_MESSAGE(r.status == 0, r.err);
    for (auto [file, want] : {std::pair{"a.exr", 65504.0f}, {"b.exr", -65504.0f}, {"c.exr", 65504.0f}}) {
        auto in = OIIO::ImageInput::open((dir / file).string());
        REQUIRE(in);
        CHECK(in->spec().format == OIIO::TypeDesc::HALF);
        std::vector<float> px(8);
        REQUIRE(in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, px.data()));
        for (float x : px) CHECK(x == want);
    }
}

TEST_CASE("stability: NaN and infinite texels read as 0") {
    fs::path dir = testing::scratchDir("nantexels");
    std::vector<float> px = {NAN, HUGE_VALF, -HUGE_VALF, 0.5f};
    auto out = OIIO::ImageOutput::create((dir / "bad.exr").string());
    OIIO::ImageSpec spec(2, 2, 1, OIIO::TypeDesc::FLOAT);
    REQUIRE(out->open((dir / "bad.exr").string(), spec));
    out->write_image(OIIO::TypeDesc::FLOAT, px.data());
    out->close();
    for (const char* f : {"point", "bilinear", "trilinear", "ewa"}) {
        std::string g = R"({"version": 1, "resolution": [8, 8], "nodes": {"i": {"type": "image", "filename": ")" +
                        (dir / "bad.exr").string() + R"(", "filter": ")" + f +
                        R"("}}, "outputs": [{"node": "i", "file": "o.exr", "dtype": "float"}]})";
        auto v = finiteBake(g);
        // The one finite texel (0.5, lower right) bounds everything.
        for (float x : v) CHECK(x <= 0.5f + 1e-6f);
    }
}

TEST_CASE("stability: rays grazing the plane at the horizon") {
    for (const char* t : kAllTextures) {
        INFO(t);
        finiteBake(plane(std::string(R"({"t": )") + t + "}", "t", kHorizonCamera));
    }
    // And the reference of the same view.
    finiteBake(plane(R"({"t": {"type": "fbm"}})", "t", kHorizonCamera), true);
}

TEST_CASE("stability: the sphere's poles and the spherical and cylindrical seams under the camera") {
    const std::string cam = R"("surface": {"shape": "sphere"}, "camera": {"type": "perspective", "eye": [0.001, 0.0, 3], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov": 40},)";
    for (const char* kind : {"spherical", "cylindrical"})
        for (const char* t : {"checkerboard", "uv", "dots", "stripes"}) {
            INFO(kind << " " << t);
            finiteBake(plane(std::string(R"({"t": {"type": ")") + t + R"(", "mapping": {"type": "mapping", "kind": ")" +
                                 kind + R"("}}})",
                             "t", cam));
        }
    // The seam of the sphere's own (u, v) faces the camera: u jumps from 1 to 0.
    finiteBake(plane(R"({"t": {"type": "checkerboard", "mapping": {"type": "mapping", "kind": "uv", "uscale": 16, "vscale": 8}}})",
                     "t", R"("surface": {"shape": "sphere"}, "camera": {"type": "perspective", "eye": [3, 0, 0.5], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov": 40},)"));
}

TEST_CASE("stability: scale-0 and singular transforms") {
    for (const char* tr : {R"([{"scale": 0}])", R"([{"scale": [1, 0, 1]}])",
                           R"([{"matrix": [1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 0, 0, 0, 1]}])"})
        for (const char* t : {"checkerboard", "fbm", "marble", "wood", "rings"}) {
            INFO(t << " " << tr);
            std::string node = std::string(R"({"type": ")") + t + R"(", "dimension": 3)";
            if (std::string(t) != "checkerboard") node = std::string(R"({"type": ")") + t + "\"";
            finiteBake(plane(R"({"t": )" + node + R"(, "mapping": {"type": "mapping", "kind": "solid", "transform": )" +
                                 tr + "}}}",
                             "t"));
        }
    // Scale 0: every point maps to the origin; fbm there is 0 (a lattice point).
    auto v = finiteBake(plane(R"({"t": {"type": "fbm", "mapping": {"type": "mapping", "kind": "solid", "transform": [{"scale": 0}]}}})", "t"));
    for (float x : v) CHECK(x == 0);
}

TEST_CASE("stability: zero, tiny, huge and parallel differentials") {
    // Resolutions from 1x1 (huge footprints) to 4096x1 (tiny, and dv/dy parallel to nothing).
    for (const char* res : {"[1, 1]", "[4096, 1]", "[1, 4096]"})
        for (const char* t : kAllTextures) {
            INFO(t << " at " << res);
            finiteBake(std::string(R"({"version": 1, "resolution": )") + res + R"(, "nodes": {"t": )" + t +
                       R"(}, "outputs": [{"node": "t", "file": "o.exr", "dtype": "float"}]})");
        }
    // A planar mapping with parallel directions makes ∂s and ∂t parallel.
    finiteBake(plane(R"({"t": {"type": "checkerboard", "mapping": {"type": "mapping", "kind": "planar", "v1": [1, 1, 0], "v2": [2, 2, 0]}}})", "t"));
}

TEST_CASE("stability: 1x1 and 1xN images under every filter and wrap") {
    fs::path dir = testing::scratchDir("tinyimages");
    for (auto size : {std::pair{1, 1}, {1, 7}, {7, 1}}) {
        std::vector<float> px(size_t(size.first) * size.second, 0.25f);
        std::string name = std::to_string(size.first) + "x" + std::to_string(size.second) + ".exr";
        auto out = OIIO::ImageOutput::create((dir / name).string());
        OIIO::ImageSpec spec(size.first, size.second, 1, OIIO::TypeDesc::FLOAT);
        REQUIRE(out->open((dir / name).string(), spec));
        out->write_image(OIIO::TypeDesc::FLOAT, px.data());
        out->close();
        for (const char* f : {"point", "bilinear", "trilinear", "ewa"})
            for (const char* w : {"repeat", "clamp", "black"}) {
                INFO(name << " " << f << " " << w);
                auto v = finiteBake(plane(std::string(R"({"i": {"type": "image", "filename": ")") + (dir / name).string() +
                                              R"(", "filter": ")" + f + R"(", "wrap": ")" + w + R"("}})",
                                          "i", kHorizonCamera));
                // A constant image under repeat or clamp is the constant everywhere the plane is hit,
                // 0 (the background) above the horizon, and between the two only in the pixels the
                // horizon crosses (their shares of plane and sky): one row of the 48 × 36 image, or
                // two where it runs along a row boundary.
                if (std::string(w) != "black") {
                    size_t between = 0;
                    for (float x : v) {
                        CHECK((x >= 0.0f && x <= 0.25f));
                        between += x != 0.25f && x != 0.0f;
                    }
                    CHECK(between <= 2 * 48);
                }
            }
    }
}

TEST_CASE("stability: mix amounts outside [0, 1] extrapolate as pbrt's Lerp does") {
    auto v = finiteBake(plane(R"({"m": {"type": "mix", "tex1": 0.25, "tex2": 0.75, "amount": -3}})", "m"));
    CHECK(v[0] == doctest::Approx(0.25 + -3 * 0.5));
    v = finiteBake(plane(R"({"m": {"type": "mix", "tex1": 0.25, "tex2": 0.75, "amount": 1e6}})", "m"));
    CHECK(v[0] == doctest::Approx(0.25 + 1e6 * 0.5));
}

TEST_CASE("stability: 0 and very large octave counts, negative roughness") {
    auto v = finiteBake(plane(R"({"f": {"type": "fbm", "octaves": 0}})", "f"));
    for (float x : v) CHECK(x == 0);  // no octaves: the sum is empty
    v = finiteBake(plane(R"({"f": {"type": "wrinkled", "octaves": 0}})", "f"));
    for (float x : v) CHECK(x == 0);
    finiteBake(plane(R"({"f": {"type": "fbm", "octaves": 64, "aamode": "none"}})", "f"));
    finiteBake(plane(R"({"f": {"type": "wrinkled", "octaves": 64, "roughness": 4, "aamode": "none"}})", "f"));
    finiteBake(plane(R"({"f": {"type": "fbm", "roughness": -0.5}})", "f"));
    finiteBake(plane(R"({"f": {"type": "marble", "roughness": -4, "octaves": 64}})", "f"));
    CHECK_THROWS_WITH_AS(compile(testing::graphFromText(plane(R"({"f": {"type": "fbm", "octaves": 65}})", "f"))),
                         "test.json: /nodes/f/octaves: 65 is out of range (must be [0, 64])", Error);
}

TEST_CASE("stability: inputs the fuzzer found render to finite images") {
    // tests/fuzz/regressions/: each once reached undefined behaviour. Read as the
    // fuzzer reads them (relative to data/examples/) and baked small.
    for (const char* file : {"camera_1e103_infinite_s.json", "constant_1e199_was_inf.json"}) {
        INFO(std::string(file));
        Graph g = Graph::parse(testing::slurp(testing::sourcePath(std::string("tests/fuzz/regressions/") + file)), file,
                               testing::sourcePath("data/examples"));
        auto cg = compile(g);
        cg->scene.width = 16;
        cg->scene.height = 12;
        for (auto& o : cg->outputs) o.dtype = DType::Float, o.srgb = false;
        auto img = bake(*cg, {});
        for (size_t i = 0; i < img[0].bytes.size() / 4; ++i) CHECK(std::isfinite(img[0].valueAsFloat(i)));
    }
}

// remap and ramp against their definitions: exact values at the ends of the
// ranges and at the stops, closed-form values between them (linear
// interpolation, smoothstep f²(3 − 2f)), clamping on and off, and every
// malformed range or stop list rejected at its JSON path.

#include <doctest/doctest.h>

#include <string>

#include "helpers.h"
#include "texbake/error.h"

namespace {

/// The value(s) of NODE (JSON) baked at one pixel.
std::vector<float> valueOf(const std::string& node) {
    return testing::bakeFloat(R"({"version": 1, "resolution": [1, 1], "nodes": {"n": )" + node +
                              R"(}, "outputs": [{"node": "n", "file": "n.exr"}]})");
}
float remap(const std::string& x, const std::string& params) {
    return valueOf(R"({"type": "remap", "tex": )" + x + (params.empty() ? "" : ", " + params) + "}")[0];
}
float ramp(float x, const std::string& stops, const std::string& interpolation) {
    return valueOf(R"({"type": "ramp", "tex": )" + std::to_string(x) + R"(, "stops": )" + stops +
                   R"(, "interpolation": ")" + interpolation + "\"}")[0];
}

std::string errorOf(const std::string& node) {
    try {
        valueOf(node);
    } catch (const texbake::Error& e) {
        return e.what();
    }
    return "(no error)";
}

}  // namespace

TEST_CASE("remap: the ends map exactly, values between linearly, clamped to out unless clamp is false") {
    const std::string levels = R"("in": [0.2, 0.8], "out": [0, 1])";
    CHECK(remap("0.2", levels) == 0.0f);
    CHECK(remap("0.8", levels) == 1.0f);
    CHECK(remap("0.5", levels) == doctest::Approx(0.5).epsilon(1e-6));
    CHECK(remap("0.35", levels) == doctest::Approx(0.25).epsilon(1e-6));  // (0.35 − 0.2)/0.6
    CHECK(remap("0.1", levels) == 0.0f);                                  // clamped
    CHECK(remap("0.95", levels) == 1.0f);
    CHECK(remap("0.1", levels + R"(, "clamp": false)") == doctest::Approx(-1.0 / 6).epsilon(1e-6));
    CHECK(remap("0.95", levels + R"(, "clamp": false)") == doctest::Approx(1.25).epsilon(1e-6));
    // Inversion: out reversed; a height in [−1, 1] into [0, 1].
    CHECK(remap("0.25", R"("out": [1, 0])") == doctest::Approx(0.75).epsilon(1e-6));
    CHECK(remap("0", R"("out": [1, 0])") == 1.0f);
    CHECK(remap("-1", R"("in": [-1, 1])") == 0.0f);
    CHECK(remap("0.5", R"("in": [-1, 1])") == doctest::Approx(0.75).epsilon(1e-6));
    // Defaults: [0, 1] → [0, 1], clamped.
    CHECK(remap("0.3", "") == doctest::Approx(0.3).epsilon(1e-6));
    CHECK(remap("7", "") == 1.0f);
    // RGB: per channel.
    auto rgb = valueOf(R"({"type": "remap", "tex": [0.2, 0.5, 0.8], "in": [0.2, 0.8]})");
    REQUIRE(rgb.size() == 3);
    CHECK(rgb[0] == 0.0f);
    CHECK(rgb[1] == doctest::Approx(0.5).epsilon(1e-6));
    CHECK(rgb[2] == 1.0f);
}

TEST_CASE("remap over a varying input (the batch path) is the closed form at every pixel") {
    // bilerp with v00 = v01 = 0, v10 = v11 = 1 is s = u; the bake's pixel
    // centres are u = (x + ½)/W.
    auto v = testing::bakeFloat(R"({"version": 1, "resolution": [16, 2], "nodes": {
        "s": {"type": "bilerp", "v00": 0, "v01": 0, "v10": 1, "v11": 1},
        "r": {"type": "remap", "tex": "s", "in": [0.25, 0.75], "out": [2, -2], "clamp": false}},
        "outputs": [{"node": "r", "file": "r.exr"}]})");
    REQUIRE(v.size() == 32);
    for (int x = 0; x < 16; ++x) {
        const double u = (x + 0.5) / 16, expected = 2 + (u - 0.25) / 0.5 * -4;
        INFO("x = " << x);
        CHECK(v[x] == doctest::Approx(expected).epsilon(1e-5).scale(1));
    }
}

TEST_CASE("ramp: exact at every stop and beyond the ends, linear, smooth and constant between") {
    const std::string stops = "[[0.2, 0.0], [0.5, 1.0], [0.9, 0.4]]";
    for (const char* mode : {"linear", "smooth", "constant"}) {
        INFO(mode);
        CHECK(ramp(0.2f, stops, mode) == 0.0f);
        CHECK(ramp(0.5f, stops, mode) == 1.0f);
        CHECK(ramp(0.9f, stops, mode) == 0.4f);
        CHECK(ramp(0.0f, stops, mode) == 0.0f);  // before the first stop: its value
        CHECK(ramp(1.0f, stops, mode) == 0.4f);  // after the last
        CHECK(ramp(-5.0f, stops, mode) == 0.0f);
    }
    // A quarter of the way from 0.2 to 0.5 (f = 0.25), and half way 0.5 → 0.9.
    CHECK(ramp(0.275f, stops, "linear") == doctest::Approx(0.25).epsilon(1e-5));
    CHECK(ramp(0.7f, stops, "linear") == doctest::Approx(0.7).epsilon(1e-5));
    CHECK(ramp(0.275f, stops, "smooth") == doctest::Approx(0.25 * 0.25 * (3 - 0.5)).epsilon(1e-5));
    CHECK(ramp(0.7f, stops, "smooth") == doctest::Approx(0.7).epsilon(1e-5));  // f = ½: smoothstep ½
    CHECK(ramp(0.275f, stops, "constant") == 0.0f);
    CHECK(ramp(0.7f, stops, "constant") == 1.0f);
    // Equal positions: a hard edge, the later stop from the position on.
    const std::string edge = "[[0, 0], [0.5, 0], [0.5, 1], [1, 1]]";
    CHECK(ramp(0.49f, edge, "linear") == 0.0f);
    CHECK(ramp(0.5f, edge, "linear") == 1.0f);
    // One stop: that value everywhere.
    CHECK(ramp(0.3f, "[[0.6, 0.25]]", "linear") == 0.25f);
    // RGB stops give RGB.
    auto c = valueOf(R"({"type": "ramp", "tex": 0.5, "stops": [[0, [1, 0, 0]], [1, [0, 0, 1]]]})");
    REQUIRE(c.size() == 3);
    CHECK(c[0] == doctest::Approx(0.5));
    CHECK(c[1] == 0.0f);
    CHECK(c[2] == doctest::Approx(0.5));
}

TEST_CASE("remap and ramp reject malformed ranges and stops at their JSON path") {
    CHECK(errorOf(R"({"type": "remap", "tex": 0.5, "in": [0.3, 0.3]})") ==
          "test.json: /nodes/n/in: the input range is empty (lo = hi = 0.3)");
    CHECK(errorOf(R"({"type": "remap", "tex": 0.5, "out": [0, 1, 2]})") ==
          "test.json: /nodes/n/out: expected [lo, hi], got an array of 3");
    CHECK(errorOf(R"({"type": "remap", "in": [0, 1]})") ==
          "test.json: /nodes/n: remap needs \"tex\" (the value to remap)");
    CHECK(errorOf(R"({"type": "ramp", "tex": 0.5, "stops": []})") ==
          "test.json: /nodes/n/stops: expected [[position, value], ...] with at least one stop, got an array of 0");
    CHECK(errorOf(R"({"type": "ramp", "tex": 0.5, "stops": [[0.5, 0], [0.2, 1]]})") ==
          "test.json: /nodes/n/stops/1/0: stops must be in order: position 0.2 comes after 0.5");
    CHECK(errorOf(R"({"type": "ramp", "tex": 0.5, "stops": [[0, 0], [1, [1, 1, 1]]]})") ==
          "test.json: /nodes/n/stops/1/1: every stop's value must be a number, as the first stop's is");
    CHECK(errorOf(R"({"type": "ramp", "tex": 0.5, "stops": [[0, 0], [1]]})") ==
          "test.json: /nodes/n/stops/1: expected [position, value], got an array of 1");
    CHECK(errorOf(R"({"type": "ramp", "tex": [1, 0, 0]})").find("/nodes/n/tex: expects a float texture") !=
          std::string::npos);
}

// The antialias node: the mean of a whole subgraph over each pixel.
// Expected values come from properties the node promises (one stratum is the
// input itself; strata that tile a pixel add up to the pixel's box integral;
// the first look refines to exactly the uniform strata), from the box
// integral of a checkerboard written out here, from stratified sampling's
// variance bound, and from `render --reference`.

#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "helpers.h"

using testing::bakeFloat;
using testing::rmse;

namespace {

/// A graph whose output is `out`, with the node table `nodes` (JSON text)
/// and an optional camera (else a flat bake of the unit square).
std::string graph(const std::string& nodes, const std::string& out, int w, int h, const std::string& camera = "") {
    return R"({"version": 1, "resolution": [)" + std::to_string(w) + ", " + std::to_string(h) + "], " + camera +
           R"("background": 0.5, "nodes": )" + nodes + R"(, "outputs": [{"node": ")" + out +
           R"(", "file": "o.exr", "dtype": "float"}]})";
}

const std::string kPlaneCamera =
    R"("camera": {"type": "perspective", "eye": [0, 0, 1], "look_at": [0, 8, 0.3], "up": [0, 0, 1], "fov": 50}, )";

bool sameBits(const std::vector<float>& a, const std::vector<float>& b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (!(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i])))) return false;
    return true;
}

/// Share of [a, b] where ⌊x⌋ is odd, summed cell by cell (b − a > 0).
double oddShare(double a, double b) {
    double odd = 0;
    for (double c = std::floor(a); c < b; c += 1) {
        const double lo = std::max(a, c), hi = std::min(b, c + 1);
        if (std::fmod(c, 2.0) != 0 && hi > lo) odd += hi - lo;
    }
    return odd / (b - a);
}

}  // namespace

TEST_CASE("antialias: one stratum, or pixels finer than the feature, leave every bit of the input") {
    const std::string checks = R"({"type": "checkerboard", "aamode": "closedform", "tex1": 0.1, "tex2": [0.9, 0.6, 0.2],
                                   "mapping": {"type": "mapping", "kind": "uv", "uscale": 16, "vscale": 16}})";
    const auto plain = bakeFloat(graph(R"({"c": )" + checks + "}", "c", 96, 72, kPlaneCamera));
    for (const char* aa : {R"("strata": 1)", R"("strata": 4, "feature": 1e9)", R"("strata": 8, "feature": 1e9, "threshold": 0.01)"}) {
        INFO(aa);
        const auto wrapped = bakeFloat(graph(R"({"c": )" + checks + R"(, "aa": {"type": "antialias", "tex": "c", )" + aa + "}}",
                                             "aa", 96, 72, kPlaneCamera));
        CHECK(sameBits(plain, wrapped));
    }
    // Point-sampled inside, one stratum: the checkerboard with aamode none.
    const std::string none = R"({"type": "checkerboard", "aamode": "none", "tex1": 0.1, "tex2": [0.9, 0.6, 0.2],
                                 "mapping": {"type": "mapping", "kind": "uv", "uscale": 16, "vscale": 16}})";
    const auto point = bakeFloat(graph(R"({"c": )" + none + "}", "c", 96, 72, kPlaneCamera));
    const auto inside = bakeFloat(graph(R"({"c": )" + checks + R"(, "aa": {"type": "antialias", "tex": "c", "strata": 1, "inside": "point"}})",
                                        "aa", 96, 72, kPlaneCamera));
    CHECK(sameBits(point, inside));
    CHECK(!sameBits(point, plain));  // the two modes differ, so the checks above can fail
}

TEST_CASE("antialias: strata that tile a pixel add up to its box integral; jittered points stay within their variance") {
    // A flat bake: pixel (x, y) is the box [x/W, (x+1)/W] × [1 − (y+1)/H, 1 − y/H]
    // of (u, v); the checkerboard is 1 where ⌊5.3u⌋ + ⌊3.7v⌋ is odd, so its
    // box mean is fs(1 − ft) + (1 − fs)ft with fs, ft each axis's odd share.
    const int W = 40, H = 32;
    const std::string checks = R"({"type": "checkerboard", "aamode": "AA", "tex1": 0, "tex2": 1,
                                   "mapping": {"type": "mapping", "kind": "uv", "uscale": 5.3, "vscale": 3.7}})";
    auto with = [&](const std::string& aamode) {
        std::string c = checks;
        c.replace(c.find("AA"), 2, aamode);
        return c;
    };
    std::vector<float> exact(size_t(W) * H);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double fs = oddShare(5.3 * x / W, 5.3 * (x + 1) / W);
            const double ft = oddShare(3.7 * (1 - double(y + 1) / H), 3.7 * (1 - double(y) / H));
            exact[size_t(y) * W + x] = float(fs * (1 - ft) + (1 - fs) * ft);
        }
    // Filter inside: 4 × 4 closed forms over strata that tile the pixel.
    const auto tiled = bakeFloat(graph(R"({"c": )" + with("closedform") +
                                       R"(, "aa": {"type": "antialias", "tex": "c", "strata": 4}})", "aa", W, H));
    double worst = 0;
    for (size_t i = 0; i < exact.size(); ++i) worst = std::max(worst, std::abs(double(tiled[i]) - exact[i]));
    CHECK(worst < 1e-5);
    // Point samples inside, m × m jittered, one per stratum: only strata an
    // edge crosses are uncertain — at most 2m − 1 of m² (a vertical and a
    // horizontal edge; the cells are wider than a pixel), each a Bernoulli
    // of variance ≤ ¼ — so each pixel is within (2m − 1)/m² and the RMSE is
    // about √((2m − 1)/4)/m² (1.5× that allowed).
    const int m = 8;
    const auto jittered = bakeFloat(graph(R"({"c": )" + with("closedform") +
                                          R"(, "aa": {"type": "antialias", "tex": "c", "strata": 8, "inside": "point"}})", "aa", W, H));
    worst = 0;
    for (size_t i = 0; i < exact.size(); ++i) worst = std::max(worst, std::abs(double(jittered[i]) - exact[i]));
    CHECK(worst <= double(2 * m - 1) / (m * m) + 1e-6);
    CHECK(rmse(jittered, exact) < 1.5 * std::sqrt((2.0 * m - 1) / 4) / (m * m));
    CHECK(rmse(jittered, exact) > 0);  // jittered, not the closed form again
}

TEST_CASE("antialias: the first look refines to exactly the uniform strata; feature keeps fine pixels as they are") {
    // A bilerp varies in every pixel: with a tiny threshold every pixel is
    // refined, to the same sub-samples as strata without a first look.
    const std::string ramp = R"({"type": "bilerp", "v00": 0, "v01": 0.3, "v10": 1, "v11": 0.2})";
    auto bake = [&](const std::string& aa) {
        return bakeFloat(graph(R"({"b": )" + ramp + R"(, "aa": {"type": "antialias", "tex": "b", )" + aa + "}}", "aa", 24, 16));
    };
    CHECK(sameBits(bake(R"("strata": 4, "threshold": 1e-9)"), bake(R"("strata": 4)")));
    // A huge threshold keeps the 2 × 2 look: for a function bilinear over
    // the pixel the mean of its four stratum centres is its value at the
    // centre (the cross term's offsets cancel).
    const auto look = bake(R"("strata": 4, "threshold": 1e9)");
    const auto centre = bakeFloat(graph(R"({"b": )" + ramp + "}", "b", 24, 16));
    double worst = 0;
    for (size_t i = 0; i < centre.size(); ++i) worst = std::max(worst, std::abs(double(look[i]) - centre[i]));
    CHECK(worst < 1e-6);
    CHECK(!sameBits(look, bake(R"("strata": 4)")));

    // On the receding plane the footprint grows towards the horizon: rows
    // whose footprint is under the feature keep the input's bits, rows whose
    // footprint is many features wide take all the strata — the bits of
    // strata without a feature.
    const std::string checks = R"({"type": "checkerboard", "tex1": 0.1, "tex2": 0.9,
                                   "mapping": {"type": "mapping", "kind": "uv", "uscale": 16, "vscale": 16}})";
    const int W = 64, H = 48;
    auto plane = [&](const std::string& aa) {
        return bakeFloat(graph(R"({"c": )" + checks + (aa.empty() ? "" : R"(, "aa": {"type": "antialias", "tex": "c", )" + aa + "}") + "}",
                               aa.empty() ? "c" : "aa", W, H, kPlaneCamera));
    };
    const auto input = plane(""), uniform = plane(R"("strata": 4)");
    auto row = [&](const std::vector<float>& v, int y) { return std::vector<float>(v.begin() + y * W, v.begin() + (y + 1) * W); };
    CHECK(!sameBits(row(uniform, H - 1), row(input, H - 1)));
    // The feature measured in (u, v), and in a solid mapping scaled by 1/16
    // (the plane's p is (u, v, 0), so footprints are 16 times shorter there,
    // and so is the feature): the same rows. Measured in (u, v) instead, the
    // second feature would refine the nearest row too.
    for (const char* measured : {R"("feature": 0.1)",
                                 R"("feature": 0.00625, "mapping": {"type": "mapping", "kind": "solid", "transform": [{"scale": 0.0625}]})"}) {
        INFO(measured);
        const auto adaptive = plane(std::string(R"("strata": 4, )") + measured);
        CHECK(sameBits(row(adaptive, H - 1), row(input, H - 1)));  // the nearest row: footprints ≤ 0.064 in (u, v)
        int farRows = 0;
        for (int y = 0; y < H; ++y)
            if (sameBits(row(adaptive, y), row(uniform, y)) && !sameBits(row(uniform, y), row(input, y))) ++farRows;
        CHECK(farRows >= 3);
    }
}

TEST_CASE("antialias: point samples inside average a ramp of noise that no filter inside can") {
    // A hard-edged ramp of fbm on the receding plane: the octave clamp makes
    // the fbm's mean, not the mean of the ramp. The reference (256 point
    // samples per pixel) is the truth; the plain bake is far from it.
    const std::string nodes = R"({"f": {"type": "fbm", "octaves": 6, "mapping": {"type": "mapping", "kind": "solid", "transform": [{"scale": 2}]}},
        "r": {"type": "ramp", "tex": "f", "stops": [[-0.2, 0.1], [-0.2, 0.9], [0.1, 0.9], [0.1, 0.3]]},
        "filtered": {"type": "antialias", "tex": "r", "strata": 4},
        "point": {"type": "antialias", "tex": "r", "strata": 4, "inside": "point"},
        "look": {"type": "antialias", "tex": "r", "strata": 4, "inside": "point", "threshold": 0.05}})";
    auto bake = [&](const char* out, bool reference = false) {
        return bakeFloat(graph(nodes, out, 96, 72, kPlaneCamera), reference, 256);
    };
    const auto ref = bake("r", true);
    const double plain = rmse(bake("r"), ref), filtered = rmse(bake("filtered"), ref), point = rmse(bake("point"), ref),
                 look = rmse(bake("look"), ref);
    INFO("plain " << plain << " filtered " << filtered << " point " << point << " first look " << look);
    CHECK(plain > 0.1);
    CHECK(point < 0.3 * plain);
    CHECK(point < filtered);
    CHECK(look < 0.5 * plain);
    // The reference ignores the node (it point-samples every pixel itself).
    CHECK(sameBits(bake("point", true), ref));
}

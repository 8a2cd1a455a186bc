// normalmap against independent math: heights whose gradient is known in
// closed form (linear through bilerp, a cubic through products), the h·∂n/∂u
// term on a cylinder, directx flipping green only, a periodic height giving a
// seamless map, finite unit normals at the sphere's poles, and the file
// written linear.

#include <doctest/doctest.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <string>

#include "helpers.h"

namespace {

struct Normal {
    double x, y, z;
};

/// The decoded normals (2·v − 1) of a bake of node "n" over W×H.
std::vector<Normal> normals(const std::string& nodes, int w, int h, const std::string& surface = "") {
    auto v = testing::bakeFloat(R"({"version": 1, "resolution": [)" + std::to_string(w) + ", " + std::to_string(h) +
                                "]" + (surface.empty() ? "" : ", \"surface\": " + surface) + R"(, "nodes": )" + nodes +
                                R"(, "outputs": [{"node": "n", "file": "n.exr"}]})");
    REQUIRE(v.size() == size_t(w) * h * 3);
    std::vector<Normal> out;
    for (size_t i = 0; i < v.size(); i += 3) out.push_back({2.0 * v[i] - 1, 2.0 * v[i + 1] - 1, 2.0 * v[i + 2] - 1});
    return out;
}

Normal unit(double x, double y, double z) {
    const double l = std::sqrt(x * x + y * y + z * z);
    return {x / l, y / l, z / l};
}

double distance(const Normal& a, const Normal& b) {
    return std::max({std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)});
}

/// `"derivatives"` for a normalmap: the exact ones where the height has
/// them, or central differences. Closed-form tests run both.
std::string derivatives(bool central) { return central ? R"("derivatives": "central", )" : ""; }

const char* kS = R"("s": {"type": "bilerp", "v00": 0, "v01": 0, "v10": 1, "v11": 1})";  // = u on the flat bake

}  // namespace

TEST_CASE("normalmap of a linear height h = a·u + b·v is (−k·a, −k·b, 1) normalised, at every pixel") {
    // bilerp of the corner values of a·s + b·t is exactly that plane.
    const double a = 0.3, b = -0.5, k = 2;
    for (bool central : {false, true}) {
        auto n = normals(R"({"h": {"type": "bilerp", "v00": 0, "v10": 0.3, "v01": -0.5, "v11": -0.2},
                             "n": {"type": "normalmap", )" + derivatives(central) + R"("height": "h", "strength": 2}})",
                         24, 16);
        const Normal expected = unit(-k * a, -k * b, 1);
        double worst = 0;
        for (const Normal& x : n) worst = std::max(worst, distance(x, expected));
        INFO("central differences: " << central);
        CHECK(worst <= 1e-3);
    }
    auto n = normals(R"({"h": {"type": "bilerp", "v00": 0, "v10": 0.3, "v01": -0.5, "v11": -0.2},
                         "n": {"type": "normalmap", "height": "h", "strength": 2}})",
                     24, 16);
    // In world space the flat bake's frame is x, y, z: the same numbers.
    auto w = normals(R"({"h": {"type": "bilerp", "v00": 0, "v10": 0.3, "v01": -0.5, "v11": -0.2},
                         "n": {"type": "normalmap", "height": "h", "strength": 2, "space": "world"}})",
                     24, 16);
    for (size_t i = 0; i < n.size(); ++i) CHECK(distance(n[i], w[i]) == 0);
    // Strength 0: the surface's own normal.
    for (const Normal& x : normals(R"({"n": {"type": "normalmap", "height": 0.7, "strength": 0}})", 4, 4))
        CHECK(distance(x, {0, 0, 1}) == 0);
}

TEST_CASE("normalmap of a cubic h = u³ follows ∂h/∂u = 3u² (the central difference's error is δ², under 1e-4)") {
    const int W = 64;
    double worstOf[2] = {0, 0};
    for (bool central : {false, true}) {
        auto n = normals(std::string("{") + kS + R"(, "s2": {"type": "scale", "tex1": "s", "tex2": "s"},
                             "h": {"type": "scale", "tex1": "s2", "tex2": "s"},
                             "n": {"type": "normalmap", )" + derivatives(central) + R"("height": "h", "strength": 0.5}})",
                         W, 4);
        double worst = 0;
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < W; ++x) {
                const double u = (x + 0.5) / W;
                worst = std::max(worst, distance(n[size_t(y) * W + x], unit(-0.5 * 3 * u * u, 0, 1)));
            }
        INFO("central differences: " << central);
        CHECK(worst <= 1e-3);
        worstOf[central] = worst;
    }
    // The exact derivative is closer than the central difference (whose
    // error, δ²·h‴/6, is what separates the two paths).
    MESSAGE("cubic: largest error " << worstOf[0] << " analytic, " << worstOf[1] << " central differences");
    CHECK(worstOf[0] < worstOf[1] / 4);
}

TEST_CASE("normalmap on a cylinder includes h·∂n/∂u: the normal of the displaced radius r + h") {
    // h = k·u around a unit cylinder: ∂p'/∂u = ∂p/∂u·(1 + h/r) + k·n with
    // |∂p/∂u| = 2πr, so the tangent-space normal is ∝ (−k, 0, 2πr(1 + k·u/r)).
    const int W = 32;
    const double k = 0.5, r = 1;
    for (bool central : {false, true}) {
        auto n = normals(std::string("{") + kS + R"(, "n": {"type": "normalmap", )" + derivatives(central) +
                             R"("height": "s", "strength": 0.5}})",
                         W, 4, R"({"shape": "cylinder"})");
        double worst = 0, withoutTerm = 0;
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < W; ++x) {
                const double u = (x + 0.5) / W;
                worst = std::max(worst, distance(n[size_t(y) * W + x], unit(-k, 0, 2 * M_PI * r * (1 + k * u / r))));
                withoutTerm = std::max(withoutTerm, distance(n[size_t(y) * W + x], unit(-k, 0, 2 * M_PI * r)));
            }
        INFO("central differences: " << central);
        CHECK(worst <= 1e-3);
        CHECK(withoutTerm > 1e-2);  // the term is not negligible here: the test can tell
    }
}

TEST_CASE("normalmap: directx flips green only") {
    const std::string h = R"("m": {"type": "mapping", "kind": "solid", "transform": [{"scale": 6}]},
                              "h": {"type": "fbm", "mapping": "m", "octaves": 5})";
    auto gl = normals("{" + h + R"(, "n": {"type": "normalmap", "height": "h", "strength": 0.05}})", 32, 32);
    auto dx = normals("{" + h + R"(, "n": {"type": "normalmap", "height": "h", "strength": 0.05, "convention": "directx"}})",
                      32, 32);
    double spread = 0;
    for (size_t i = 0; i < gl.size(); ++i) {
        CHECK(gl[i].x == dx[i].x);
        CHECK(gl[i].z == dx[i].z);
        CHECK(std::abs(gl[i].y + dx[i].y) <= 1e-6);
        spread = std::max(spread, std::abs(gl[i].y));
    }
    CHECK(spread > 0.05);  // the green channel varies: flipping it is visible
}

TEST_CASE("normalmap of a periodic height tiles: opposite edges continue each other like neighbouring pixels") {
    const int W = 128, H = 128;
    auto n = normals(R"({"m": {"type": "mapping", "kind": "solid", "transform": [{"scale": 4}]},
                         "h": {"type": "fbm", "mapping": "m", "period": [4, 4, 0], "octaves": 6},
                         "n": {"type": "normalmap", "height": "h", "strength": 0.03}})",
                     W, H);
    auto at = [&](int x, int y) { return n[size_t(y) * W + x]; };
    double seam = 0, interior = 0;
    for (int y = 0; y < H; ++y) {
        seam += distance(at(W - 1, y), at(0, y));
        interior += distance(at(W / 2, y), at(W / 2 - 1, y));
    }
    for (int x = 0; x < W; ++x) {
        seam += distance(at(x, H - 1), at(x, 0));
        interior += distance(at(x, H / 2), at(x, H / 2 - 1));
    }
    MESSAGE("mean step across the wrap " << seam / (W + H) << ", between interior neighbours " << interior / (W + H));
    CHECK(seam < 1.5 * interior);
}

TEST_CASE("normalmap on the sphere: finite unit normals everywhere, the pole rows too, in both spaces") {
    for (const char* space : {"tangent", "world"}) {
        INFO(space);
        auto n = normals(std::string(R"({"m": {"type": "mapping", "kind": "solid", "transform": [{"scale": 3}]},
                             "h": {"type": "fbm", "mapping": "m", "octaves": 5},
                             "n": {"type": "normalmap", "height": "h", "strength": 0.05, "space": ")") + space + "\"}}",
                         32, 32, R"({"shape": "sphere"})");
        for (const Normal& x : n) {
            REQUIRE(std::isfinite(x.x));
            REQUIRE(std::isfinite(x.y));
            REQUIRE(std::isfinite(x.z));
            CHECK(std::abs(std::sqrt(x.x * x.x + x.y * x.y + x.z * x.z) - 1) < 2e-3);
        }
    }
}

TEST_CASE("a normal map's integer file is linear by default (engines read it as data), sRGB only when asked") {
    namespace fs = std::filesystem;
    fs::path dir = testing::scratchDir("normalmap_file");
    testing::writeFile(dir / "g.json", R"({"version": 1, "resolution": [4, 4], "nodes": {"n": {"type": "normalmap", "height": 0}},
        "outputs": [{"node": "n", "file": "lin.png"}, {"node": "n", "file": "srgb.png", "encoding": "sRGB"}]})");
    REQUIRE(testing::runTexbake("render " + (dir / "g.json").string()).status == 0);
    for (auto [file, space, green] : {std::tuple<const char*, const char*, int>{"lin.png", "Linear", 128},
                                      {"srgb.png", "sRGB", 188}}) {
        auto in = OIIO::ImageInput::open((dir / file).string());
        REQUIRE(in);
        CHECK(in->spec().get_string_attribute("oiio:ColorSpace") == space);
        std::vector<uint8_t> px(4 * 4 * 3);
        REQUIRE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data()));
        CHECK(int(px[1]) == green);  // flat: 0.5 → 128 linear, 188 through the sRGB curve
        CHECK(int(px[2]) == 255);
    }
}

TEST_CASE("normalmap of noise heights uses their analytic derivatives: equal to central differences of the same heights") {
    // "derivatives": "central" takes central differences of the same height
    // (step: half a pixel's footprint in u). The two agree to the central
    // difference's own error, which shrinks as the pixels do (δ² · h‴):
    // compared at two resolutions.
    auto compare = [](const std::string& height, int res, double* mean = nullptr) {
        const std::string base = R"({"m": {"type": "mapping", "kind": "solid", "transform": [{"scale": 3}]},
                                     "h": )" + height + ",";
        const auto analytic = normals(base + R"("n": {"type": "normalmap", "height": "h", "strength": 0.05}})", res, res);
        const auto central = normals(base + R"("n": {"type": "normalmap", "height": "h", "strength": 0.05,
                                     "derivatives": "central"}})", res, res);
        double worst = 0, sum = 0;
        for (size_t i = 0; i < analytic.size(); ++i) {
            worst = std::max(worst, distance(analytic[i], central[i]));
            sum += distance(analytic[i], central[i]);
        }
        if (mean) *mean = sum / double(analytic.size());
        return worst;
    };
    for (const char* h : {R"({"type": "fbm", "mapping": "m", "octaves": 4, "aamode": "none"})",
                          R"({"type": "noise", "mapping": "m"})",
                          // (in [−2, 2]: the remap never clamps, its slope 0.25 carries through)
                          R"({"type": "remap", "tex": {"type": "fbm", "mapping": "m", "octaves": 4}, "in": [-2, 2]})"}) {
        INFO(std::string(h));
        const double coarse = compare(h, 96), fine = compare(h, 384);
        MESSAGE(std::string(h) << ": largest normal difference, analytic vs central, " << coarse << " at 96², " << fine
                               << " at 384²");
        CHECK(fine < 0.02);
        CHECK(fine < coarse / 4);  // the central difference converges to the analytic normal like δ²
    }
    // wrinkled's |noise| and a clamping remap have creases, where a central
    // difference straddling one is not a derivative. Pixels that straddle one
    // are a share ∝ the pixel size, so the mean difference falls at least
    // linearly with it.
    for (const char* h : {R"({"type": "wrinkled", "mapping": "m", "octaves": 3, "aamode": "none"})",
                          R"({"type": "remap", "tex": {"type": "fbm", "mapping": "m", "octaves": 4}, "in": [-0.4, 0.4]})"}) {
        INFO(std::string(h));
        double coarse = 0, fine = 0;
        compare(h, 96, &coarse);
        compare(h, 384, &fine);
        MESSAGE(std::string(h) << ": mean normal difference, analytic vs central, " << coarse << " at 96², " << fine
                               << " at 384²");
        CHECK(fine < 0.01);
        CHECK(fine < coarse / 2);
    }
}

TEST_CASE("normalmap of a bilinear image lookup: exact slope of the bilinear surface (a ramp image gives h = s)") {
    // A 16×4 float image whose texel x holds (x + 0.5)/16: read bilinearly
    // between texel centres it is exactly h = s, so ∂h/∂u = 1 and the normal
    // is (−k, 0, 1) normalised wherever the four texels lie inside the image.
    auto dir = testing::scratchDir("ramp_image");
    const int W = 16, H = 4;
    std::vector<float> texels;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) texels.push_back((x + 0.5f) / W);
    auto out = OIIO::ImageOutput::create((dir / "ramp.exr").string());
    REQUIRE(out);
    REQUIRE(out->open((dir / "ramp.exr").string(), OIIO::ImageSpec(W, H, 1, OIIO::TypeDesc::FLOAT)));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, texels.data()));
    out->close();
    const double k = 0.5;
    for (bool central : {false, true}) {
        testing::writeFile(dir / "g.json", R"({"version": 1, "resolution": [64, 8], "nodes": {
            "h": {"type": "image", "filename": "ramp.exr", "filter": "bilinear", "wrap": "clamp"},
            "n": {"type": "normalmap", )" + derivatives(central) + R"("height": "h", "strength": 0.5}},
            "outputs": [{"node": "n", "file": "n.exr", "dtype": "float"}]})");
        auto r = testing::runInProcess("render " + (dir / "g.json").string() + " --outdir " + dir.string());
        REQUIRE_MESSAGE(r.status == 0, r.err);
        auto in = OIIO::ImageInput::open((dir / "n.exr").string());
        REQUIRE(in);
        std::vector<float> v(64 * 8 * 3);
        REQUIRE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, v.data()));
        const Normal expected = unit(-k, 0, 1);
        double worst = 0;
        int compared = 0;
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 64; ++x) {
                const double u = (x + 0.5) / 64;
                // Inside the texel centres, with room for the central step.
                if (u < 1.0 / W || u > 1 - 1.0 / W) continue;
                const size_t i = (size_t(y) * 64 + x) * 3;
                worst = std::max(worst, distance({2.0 * v[i] - 1, 2.0 * v[i + 1] - 1, 2.0 * v[i + 2] - 1}, expected));
                ++compared;
            }
        INFO("central differences: " << central << ", " << compared << " pixels");
        CHECK(compared > 300);
        CHECK(worst <= 1e-4);
    }
}

TEST_CASE("normalmap of a minified image height: pbrt's difference over half the footprint, not the texel's slope") {
    // A 64×64 random height baked over 16×16 (4 texels a pixel): the bilinear
    // slope at a sample point sees one texel and none of the edges the
    // footprint covers (a minified checker's is 0). Where minified the exact
    // path takes pbrt's BumpMap difference instead, written out here: δu =
    // ½(|∂u/∂x| + |∂u/∂y|) = 1/32, ∂h/∂u = (h(u + δu, v) − h(u, v))/δu with h
    // the image read bilinearly at its finest level, likewise v (∂v/∂y =
    // −1/16 on the bake grid, so δv = 1/32 too); on the flat bake the normal
    // is (−k·∂h/∂u, −k·∂h/∂v, 1) normalised.
    auto dir = testing::scratchDir("minified_height");
    const int N = 64, R = 16;
    std::vector<float> texels(size_t(N) * N);
    uint32_t seed = 12345;
    for (float& t : texels) {
        seed = seed * 1664525u + 1013904223u;
        t = float(seed >> 8) / float(1 << 24);
    }
    auto out = OIIO::ImageOutput::create((dir / "h.exr").string());
    REQUIRE(out);
    REQUIRE(out->open((dir / "h.exr").string(), OIIO::ImageSpec(N, N, 1, OIIO::TypeDesc::FLOAT)));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, texels.data()));
    out->close();
    // (s, t) = (0, 0) is the image's lower left, rows stored from the top; repeat wrap.
    auto at = [&](int x, int y) { return double(texels[size_t(((y % N) + N) % N) * N + ((x % N) + N) % N]); };
    auto bilerp = [&](double s, double t) {
        const double x = s * N - 0.5, y = (1 - t) * N - 0.5;
        const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
        const double fx = x - x0, fy = y - y0;
        return (1 - fx) * (1 - fy) * at(x0, y0) + fx * (1 - fy) * at(x0 + 1, y0) + (1 - fx) * fy * at(x0, y0 + 1) +
               fx * fy * at(x0 + 1, y0 + 1);
    };
    const double k = 0.05, du = 0.5 / R, dv = 0.5 / R;
    const auto got = normals(R"({"h": {"type": "image", "filename": ")" + (dir / "h.exr").string() +
                                 R"(", "filter": "bilinear"}, "n": {"type": "normalmap", "height": "h", "strength": 0.05}})",
                             R, R);
    double worst = 0, flat = 0;
    for (int y = 0; y < R; ++y)
        for (int x = 0; x < R; ++x) {
            const double u = (x + 0.5) / R, v = 1 - (y + 0.5) / R, h = bilerp(u, v);
            const double hu = (bilerp(u + du, v) - h) / du, hv = (bilerp(u, v + dv) - h) / dv;
            const Normal& n = got[size_t(y) * R + x];
            worst = std::max(worst, distance(n, unit(-k * hu, -k * hv, 1)));
            flat = std::max(flat, 1 - n.z);
        }
    CHECK(flat > 0.01);      // not the flat map the texel slopes gave
    CHECK(worst <= 2e-5);
}

// The camera loops (src/geometry/camera.inc) against the per-sample
// formulation (tests/reference/camera_scalar.h) bit for bit on every build,
// their differentials against finite differences of the hit, and the plane's
// horizon against counted rays.

#include <doctest/doctest.h>

#include <algorithm>
#include <cstring>
#include <iterator>
#include <limits>

#include "core/isa.h"
#include "helpers.h"
#include "mappings/mapping.h"
#include "texbake/probe.h"
#include "texbake/scene.h"
#include "core/program.h"
#include "geometry/camera.h"
#include "reference/camera_scalar.h"

using namespace texbake;

namespace {

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// The first field of two batches whose bits differ at sample i, or "".
std::string firstDifference(const texbake::SampleBatch& a, const texbake::SampleBatch& b, size_t i) {
    auto v3d = [&](const char* name, const texbake::Vec3Array<double>& x, const texbake::Vec3Array<double>& y) {
        return sameBits(x.x[i], y.x[i]) && sameBits(x.y[i], y.y[i]) && sameBits(x.z[i], y.z[i]) ? "" : name;
    };
    auto v3f = [&](const char* name, const texbake::Vec3Array<float>& x, const texbake::Vec3Array<float>& y) {
        return sameBits(x.x[i], y.x[i]) && sameBits(x.y[i], y.y[i]) && sameBits(x.z[i], y.z[i]) ? "" : name;
    };
    for (const char* d : {v3d("p", a.p, b.p), v3f("n", a.nrm, b.nrm), v3f("dpdu", a.dpdu, b.dpdu),
                          v3f("dpdv", a.dpdv, b.dpdv), v3f("dndu", a.dndu, b.dndu), v3f("dndv", a.dndv, b.dndv),
                          v3f("dpdx", a.dpdx, b.dpdx), v3f("dpdy", a.dpdy, b.dpdy)})
        if (*d) return d;
    if (!sameBits(a.u[i], b.u[i])) return "u";
    if (!sameBits(a.v[i], b.v[i])) return "v";
    if (!sameBits(a.dudx[i], b.dudx[i]) || !sameBits(a.dudy[i], b.dudy[i])) return "du";
    if (!sameBits(a.dvdx[i], b.dvdx[i]) || !sameBits(a.dvdy[i], b.dvdy[i])) return "dv";
    if (a.pixel[i] != b.pixel[i]) return "pixel";
    if (a.hit[i] != b.hit[i]) return "hit";
    return "";
}

}  // namespace

TEST_CASE("the camera loops give the bits of the per-sample formulation, on every surface, hits and misses") {
    // Expected values: tests/reference/camera_scalar.h, the geometry one
    // sample at a time through Surface::intersect, Surface::at and
    // leastSquaresUV with their branches (the formulation the vectorised
    // loops were derived from). Cameras: the examples' (receding plane,
    // sphere and cylinder swatches), grazing ones, one inside the cylinder,
    // one looking straight down on the plane, one at a pole, one with the
    // surface behind it (all misses), and the bake grid without a camera.
    struct Setup {
        texbake::Shape shape;
        double radius, zmin, zmax;
        bool camera;
        texbake::Vec3 eye, lookAt, up;
        double fov;
    };
    using texbake::Shape;
    const Setup setups[] = {
        {Shape::Plane, 1, -1, 1, true, {0, 0, 1}, {0, 8, 0.3}, {0, 0, 1}, 50},
        {Shape::Plane, 1, -1, 1, true, {0.3, -2, 0.05}, {0.5, 30, 0}, {0, 0, 1}, 70},   // grazing
        {Shape::Plane, 1, -1, 1, true, {0.5, 0.5, 3}, {0.5, 0.5, 0}, {0, 1, 0}, 40},     // straight down
        {Shape::Plane, 1, -1, 1, true, {0, 0, -1}, {0, 5, -2}, {0, 0, 1}, 60},          // below, looking away
        {Shape::Sphere, 1, -1, 1, true, {0, -3, 0.5}, {0, 0, 0}, {0, 0, 1}, 45},
        {Shape::Sphere, 2.5, -1, 1, true, {0, 0, 6}, {0, 0, 0}, {0, 1, 0}, 60},          // at the pole
        {Shape::Sphere, 1, -1, 1, true, {0, 0.2, 0}, {0, 1, 0.1}, {0, 0, 1}, 90},        // from inside
        {Shape::Cylinder, 1, -1, 1, true, {0, -3, 0.3}, {0, 0, 0}, {0, 0, 1}, 50},
        {Shape::Cylinder, 0.5, -2, 3, true, {0, 0, 0.5}, {1, 0.2, 1}, {0, 0, 1}, 100},   // inside, past the ends
        {Shape::Cylinder, 1, 1, 1, true, {0, -4, 1}, {0, 0, 1}, {0, 0, 1}, 30},          // zero height
        {Shape::Plane, 1, -1, 1, false, {}, {}, {}, 0},
        {Shape::Sphere, 1, -1, 1, false, {}, {}, {}, 0},
        {Shape::Cylinder, 1.5, -0.5, 2, false, {}, {}, {}, 0},
    };
    size_t compared = 0, hits = 0, samples = 0, kernelRuns = 0;
    for (size_t k = 0; k < std::size(setups); ++k) {
        const Setup& s = setups[k];
        texbake::Scene scene;
        scene.width = 97;
        scene.height = 61;
        scene.surface.shape = s.shape;
        scene.surface.radius = s.radius;
        scene.surface.zmin = s.zmin;
        scene.surface.zmax = s.zmax;
        if (s.camera) scene.camera = texbake::Camera{s.eye, s.lookAt, s.up, s.fov};
        // Every pixel centre, then jittered sub-pixel positions, in batches of
        // sizes that are not multiples of the loops' chunk.
        std::vector<double> rx, ry;
        std::vector<uint32_t> pix;
        for (int y = 0; y < scene.height; ++y)
            for (int x = 0; x < scene.width; ++x) {
                rx.push_back(x + 0.5), ry.push_back(y + 0.5), pix.push_back(uint32_t(y * scene.width + x));
                rx.push_back(x + 0.13 * ((x * 7 + y) % 8)), ry.push_back(y + 0.11 * ((y * 5 + x) % 9));
                pix.push_back(uint32_t(y * scene.width + x));
            }
        for (double footprint : {1.0, 0.0625}) {
            for (size_t start = 0; start < rx.size();) {
                const size_t n = std::min<size_t>(rx.size() - start, 200 + start % 57);
                texbake::SampleBatch want;
                reference::generateScalar(scene, rx.data() + start, ry.data() + start, pix.data() + start, n,
                                          footprint, want);
                // Scene::generate as the bake calls it, then the camera loops
                // of every instruction set this CPU has.
                std::vector<const char*> choices = {"default"};
                choices.insert(choices.end(), texbake::isa::kBuildNames.begin(), texbake::isa::kBuildNames.end());
                for (const char* isa : choices) {
                    texbake::SampleBatch got;
                    const texbake::CameraKernels* kern = texbake::cameraKernelsFor(isa);
                    if (std::string(isa) == "default") {
                        scene.generate(rx.data() + start, ry.data() + start, pix.data() + start, n, footprint, got);
                    } else if (kern && s.camera) {
                        got.resize(n);
                        kern->run(texbake::CameraFrame(*scene.camera, scene.width, scene.height), scene.surface,
                                  rx.data() + start, ry.data() + start, pix.data() + start, n, footprint, got, nullptr);
                        ++kernelRuns;
                    } else if (kern && s.shape == texbake::Shape::Plane) {  // the bake grid's own loop
                        got.resize(n);
                        kern->grid(rx.data() + start, ry.data() + start, pix.data() + start, n, footprint,
                                   scene.width, scene.height, got, texbake::kAllFields);
                        ++kernelRuns;
                    } else {
                        continue;
                    }
                    for (size_t i = 0; i < n; ++i) {
                        const std::string d = firstDifference(got, want, i);
                        if (!d.empty()) {
                            FAIL_CHECK(std::string(isa) << ", setup " << k << ", sample " << start + i << ": " << d << " differs");
                            break;
                        }
                    }
                    compared += n;
                }
                for (size_t i = 0; i < n; ++i) hits += want.hit[i];
                samples += n;
                start += n;
            }
        }
    }
    MESSAGE(compared << " samples compared (" << samples << " positions, " << hits << " of them hits; "
                     << kernelRuns << " batches through a chosen instruction set)");
    CHECK(hits > samples / 3);
    CHECK(hits < samples);  // misses were compared too
    CHECK(kernelRuns > 0);  // at least the base build, which every CPU runs
}

TEST_CASE("the camera's differentials are the derivatives of the hit point and of (u, v) at the pixel") {
    // Expected values: central differences of the hit points themselves,
    // (p(x + h) − p(x − h)) / 2h with h = 1e-3 pixels (error O(h²)); the
    // hit positions are held to the per-sample formulation by the test above.
    // dp/dx is the derivative of the ray's hit on the tangent plane, which
    // agrees with the surface to first order, so the two must match. A chord
    // one pixel long (pbrt's offset rays) is not the derivative: on the
    // receding plane it differs by far more than the tolerance, checked too.
    struct Setup {
        texbake::Shape shape;
        texbake::Vec3 eye, lookAt;
    };
    using texbake::Shape;
    const Setup setups[] = {
        {Shape::Plane, {0, 0, 1}, {0, 8, 0.3}},
        {Shape::Plane, {0.3, -2, 0.2}, {0.5, 30, 0}},
        {Shape::Sphere, {0, -3, 0.5}, {0, 0, 0}},
        {Shape::Cylinder, {0.4, -3, 0.3}, {0, 0, 0}},
    };
    size_t checked = 0;
    double chordGap = 0;
    for (const Setup& s : setups) {
        texbake::Scene scene;
        scene.width = 64;
        scene.height = 48;
        scene.surface.shape = s.shape;
        scene.camera = texbake::Camera{s.eye, s.lookAt, {0, 0, 1}, 50};
        const double h = 1e-3;
        for (int y = 1; y < 48; y += 3)
            for (int x = 1; x < 64; x += 3) {
                const double cx = x + 0.5, cy = y + 0.5;
                const double rx[7] = {cx, cx + h, cx - h, cx, cx, cx + 1, cx};
                const double ry[7] = {cy, cy, cy, cy + h, cy - h, cy, cy + 1};
                const uint32_t pix[7] = {0, 0, 0, 0, 0, 0, 0};
                texbake::SampleBatch b;
                scene.generate(rx, ry, pix, 7, 1.0, b);
                if (!std::all_of(b.hit.begin(), b.hit.begin() + 7, [](uint8_t v) { return v != 0; })) continue;
                // Not across the seam of u, nor where the surface turns away (a
                // silhouette, where the derivative's own change is steep).
                if (std::abs(b.u[1] - b.u[2]) > 0.25 || std::abs(b.u[3] - b.u[4]) > 0.25) continue;
                auto check = [&](int plus, int minus, const texbake::Vec3Array<float>& dp, const std::vector<float>& du,
                                 const std::vector<float>& dv) {
                    const double fx = (b.p.x[plus] - b.p.x[minus]) / (2 * h), fy = (b.p.y[plus] - b.p.y[minus]) / (2 * h),
                                 fz = (b.p.z[plus] - b.p.z[minus]) / (2 * h);
                    const double len = std::sqrt(fx * fx + fy * fy + fz * fz);
                    const double tol = 2e-4 * len + 1e-9;
                    CHECK(std::abs(dp.x[0] - fx) <= tol);
                    CHECK(std::abs(dp.y[0] - fy) <= tol);
                    CHECK(std::abs(dp.z[0] - fz) <= tol);
                    const double fu = (b.u[plus] - b.u[minus]) / (2 * h), fv = (b.v[plus] - b.v[minus]) / (2 * h);
                    CHECK(std::abs(du[0] - fu) <= 2e-4 * (std::abs(fu) + std::abs(fv)) + 1e-9);
                    CHECK(std::abs(dv[0] - fv) <= 2e-4 * (std::abs(fu) + std::abs(fv)) + 1e-9);
                    ++checked;
                };
                check(1, 2, b.dpdx, b.dudx, b.dvdx);
                check(3, 4, b.dpdy, b.dudy, b.dvdy);
                if (s.shape == Shape::Plane) {  // the one-pixel chord down the image, relative to the derivative
                    const double gx = b.p.x[6] - b.p.x[0] - b.dpdy.x[0], gy = b.p.y[6] - b.p.y[0] - b.dpdy.y[0];
                    chordGap = std::max(chordGap, std::hypot(gx, gy) / std::hypot(b.dpdy.x[0], b.dpdy.y[0]));
                }
            }
    }
    MESSAGE(checked << " derivatives checked; the one-pixel chord differs from the derivative by up to "
                    << chordGap * 100 << "%");
    CHECK(checked > 800);
    CHECK(chordGap > 0.02);  // far beyond the tolerance: the test tells a chord from the derivative
}

TEST_CASE("the plane's horizon: each pixel's covered share against counted rays, and the samples moved onto it") {
    // Expected values: the share of a 512 × 512 grid of point rays over the
    // pixel (Scene::generate without coverage, whose hits the test above
    // holds to the per-sample formulation) that hit the plane; a straight
    // edge across the grid is counted to within about 2/512. Cameras: level,
    // rolled (a slanted horizon), pitched up from below the plane, and
    // looking straight along it.
    struct Setup {
        texbake::Vec3 eye, lookAt, up;
    };
    const Setup setups[] = {
        {{0, 0, 1}, {0, 8, 0.3}, {0, 0, 1}},
        {{0, 0, 0.5}, {0, 10, 0}, {0.3, 0, 1}},
        {{0.2, 0, -0.7}, {0, 10, 0.5}, {0, 0, 1}},
        {{0, 0, 0.01}, {0, 100, 0.01}, {0, 0, 1}},
    };
    size_t straddling = 0, moved = 0;
    double worst = 0;
    const int k = 512;
    std::vector<double> gx(size_t(k) * k), gy(size_t(k) * k);
    std::vector<uint32_t> gp(size_t(k) * k, 0);
    texbake::SampleBatch grid;  // one for every pixel: its arrays allocated once
    for (const Setup& s : setups) {
        texbake::Scene scene;
        scene.width = 40;
        scene.height = 30;
        scene.camera = texbake::Camera{s.eye, s.lookAt, s.up, 50};
        std::vector<double> rx, ry;
        std::vector<uint32_t> pix;
        for (int y = 0; y < 30; ++y)
            for (int x = 0; x < 40; ++x) rx.push_back(x + 0.5), ry.push_back(y + 0.5), pix.push_back(uint32_t(y * 40 + x));
        const size_t n = rx.size();
        texbake::SampleBatch plain, covered;
        std::vector<float> cov(n);
        scene.generate(rx.data(), ry.data(), pix.data(), n, 1.0, plain);
        scene.generate(rx.data(), ry.data(), pix.data(), n, 1.0, covered, cov.data());
        for (size_t i = 0; i < n; ++i) {
            INFO("camera at " << s.eye.z << ", pixel " << i << ", coverage " << cov[i]);
            CHECK((cov[i] >= 0 && cov[i] <= 1));
            CHECK(bool(covered.hit[i]) == (cov[i] > 0));  // on the plane wherever any of the pixel is
            if (cov[i] == 1) CHECK(firstDifference(covered, plain, i).empty());  // untouched: the same bits
            if (cov[i] == 0 || cov[i] == 1) continue;
            ++straddling;
            moved += !plain.hit[i];
            // Count the pixel's rays.
            for (int a = 0; a < k; ++a)
                for (int b = 0; b < k; ++b) {
                    gx[size_t(a) * k + b] = rx[i] - 0.5 + (b + 0.5) / k;
                    gy[size_t(a) * k + b] = ry[i] - 0.5 + (a + 0.5) / k;
                }
            scene.generate(gx.data(), gy.data(), gp.data(), gx.size(), 1.0 / k, grid);
            size_t hits = 0;
            for (size_t j = 0; j < gx.size(); ++j) hits += grid.hit[j];
            const double share = double(hits) / double(gx.size());
            worst = std::max(worst, std::abs(share - cov[i]));
            CHECK(std::abs(share - cov[i]) <= 2.0 / k);
        }
    }
    MESSAGE(straddling << " pixels the horizon crosses (" << moved << " of them moved onto the plane), largest "
                       << "difference from the counted share " << worst);
    CHECK(straddling >= 80);
    CHECK(moved > 10);
}

TEST_CASE("a bake across the horizon: each pixel the mean of plane and background in their shares") {
    // Expected values: render --reference's pixel means (4096 stratified
    // point samples, each on the plane or not), against which a pixel the
    // horizon crosses may differ by the reference's noise only; a constant
    // over the plane makes the pixel's value its covered share alone.
    const std::string graph = R"({"version": 1, "resolution": [32, 24],
        "camera": {"type": "perspective", "eye": [0, 0, 0.5], "look_at": [0, 10, 0], "up": [0.3, 0, 1], "fov": 50},
        "background": [0.2, 0.2, 0.2], "nodes": {"c": {"type": "constant", "value": 0.9}},
        "outputs": [{"node": "c", "file": "c.exr"}]})";
    const std::vector<float> got = testing::bakeFloat(graph), want = testing::bakeFloat(graph, true, 4096);
    REQUIRE(got.size() == want.size());
    size_t between = 0;
    double worst = 0;
    for (size_t i = 0; i < got.size(); ++i) {
        between += got[i] > 0.2f + 1e-6f && got[i] < 0.9f - 1e-6f;
        worst = std::max(worst, double(std::abs(got[i] - want[i])));
    }
    MESSAGE(between << " values between sky and plane; largest difference from the reference " << worst);
    CHECK(between >= 24);  // the slanted horizon crosses every column, one pixel or two
    CHECK(worst <= 0.01);  // 4096 stratified samples of a straight edge: ~1/64 · 0.7 at worst
    // probe --pixel reports what render stored, the share with it.
    auto cg = texbake::compile(testing::graphFromText(graph));
    for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 32; ++x) {
            const texbake::ProbeSample p = texbake::probePixel(*cg, x, y);
            const float v = got[size_t(y) * 32 + x];
            CHECK(p.value[0] == v);
            CHECK(((p.coverage > 0 && p.coverage < 1) == (v > 0.2f + 1e-6f && v < 0.9f - 1e-6f)));
        }
}

TEST_CASE("a bake evaluates the rays that hit only: each hit pixel is its probe's value, each miss the background") {
    // Expected values: probe --pixel, which evaluates the graph on that
    // pixel's sample alone (no batch to leave misses out of), bit for bit at
    // every pixel the sphere covers; the background, exactly, at the others.
    // The sphere covers about half the frame, so most batches mix hits and
    // misses; a value put back at the wrong sample fails here.
    const std::string graph = R"({"version": 1, "resolution": [160, 120], "surface": {"shape": "sphere"},
        "camera": {"type": "perspective", "eye": [2.2, 0.4, 2.2], "look_at": [0.3, 0, 0], "up": [0, 0, 1], "fov": 45},
        "background": [0.25, 0.5, 0.75],
        "nodes": {"m": {"type": "mapping", "kind": "spherical"}, "t": {"type": "uv", "mapping": "m"},
                  "n": {"type": "fbm", "octaves": 4, "mapping": {"type": "mapping", "kind": "solid"}},
                  "c": {"type": "mix", "tex1": "t", "tex2": [1, 0, 0], "amount": "n"}},
        "outputs": [{"node": "c", "file": "c.exr"}]})";
    int channels = 0;
    const std::vector<float> got = testing::bakeFloat(graph, false, 64, 1, &channels);
    REQUIRE(channels == 3);
    REQUIRE(got.size() == size_t(160 * 120 * 3));
    auto cg = texbake::compile(testing::graphFromText(graph));
    size_t hits = 0, misses = 0, wrong = 0;
    const float bg[3] = {0.25f, 0.5f, 0.75f};
    for (int y = 0; y < 120; ++y)
        for (int x = 0; x < 160; ++x) {
            const texbake::ProbeSample p = texbake::probePixel(*cg, x, y);
            const float* v = &got[(size_t(y) * 160 + x) * 3];
            (p.hit ? hits : misses)++;
            for (int c = 0; c < 3; ++c) wrong += v[c] != (p.hit ? float(p.value[c]) : bg[c]);
        }
    MESSAGE(hits << " hits, " << misses << " misses");
    CHECK(hits > 4000);
    CHECK(misses > 4000);
    CHECK(wrong == 0);
}

// Every mapping's analytic derivatives against a central finite difference of
// the same mapping, at many points: near the sphere's poles and on both sides
// of the atan2 seam too. The finite difference moves along the surface's own
// parametrisation, so it checks the whole chain surface → transform → mapping.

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

struct Probe {
    double u, v, a, b;  ///< surface point (u, v) and tangent direction a·dpdu + b·dpdv
};

std::shared_ptr<const Mapping> mappingFrom(const std::string& mappingJson) {
    std::string g = R"({"version": 1, "nodes": {"m": )" + mappingJson +
                    R"(, "t": {"type": "uv", "mapping": "m"}}, "outputs": [{"node": "t", "file": "x.exr"}]})";
    static std::vector<std::unique_ptr<CompiledGraph>> keep;
    keep.push_back(compile(testing::graphFromText(g)));
    REQUIRE(keep.back()->mappings.size() == 1);
    return keep.back()->mappings[0].mapping;
}

std::shared_ptr<const Mapping> solidFrom(const std::string& mappingJson) {
    std::string g = R"({"version": 1, "nodes": {"m": )" + mappingJson +
                    R"(, "t": {"type": "checkerboard", "dimension": 3, "mapping": "m"}}, "outputs": [{"node": "t", "file": "x.exr"}]})";
    static std::vector<std::unique_ptr<CompiledGraph>> keep;
    keep.push_back(compile(testing::graphFromText(g)));
    return keep.back()->mappings[0].mapping;
}

/// One sample at surface (u, v) whose x differential is eps·(a·dpdu + b·dpdv).
void fill(const Surface& surf, double u, double v, double a, double b, double eps, SampleBatch& batch, size_t i) {
    SurfacePoint sp = surf.at(u, v);
    Vec3 dp = (sp.dpdu * a + sp.dpdv * b) * eps;
    batch.p.x[i] = sp.p.x;
    batch.p.y[i] = sp.p.y;
    batch.p.z[i] = sp.p.z;
    batch.dpdx.x[i] = float(dp.x);
    batch.dpdx.y[i] = float(dp.y);
    batch.dpdx.z[i] = float(dp.z);
    batch.dpdy.x[i] = batch.dpdy.y[i] = batch.dpdy.z[i] = 0;
    batch.u[i] = u;
    batch.v[i] = v;
    batch.dudx[i] = float(a * eps);
    batch.dvdx[i] = float(b * eps);
    batch.dudy[i] = batch.dvdy[i] = 0;
}

double wrapDiff(double d, bool periodic) { return periodic ? d - std::round(d) : d; }

/// Checks ds/dx and dt/dx at every probe against (f(x + λ) − f(x − λ)) / 2λ.
void checkAgainstFiniteDifferences(const Mapping& m, const Surface& surf, const std::vector<Probe>& probes,
                                   bool sPeriodic, bool tPeriodic, const char* what) {
    const double lambda = 0.05;
    for (const Probe& pr : probes) {
        // Scale the differential to stay well inside one period of the angles.
        SurfacePoint sp = surf.at(pr.u, pr.v);
        double rho = std::max(1e-6, std::hypot(sp.p.x, sp.p.y));
        double eps = 1e-2 * std::min(1.0, rho);
        SampleBatch b;
        b.resize(3);
        fill(surf, pr.u, pr.v, pr.a, pr.b, eps, b, 0);
        fill(surf, pr.u + lambda * eps * pr.a, pr.v + lambda * eps * pr.b, pr.a, pr.b, eps, b, 1);
        fill(surf, pr.u - lambda * eps * pr.a, pr.v - lambda * eps * pr.b, pr.a, pr.b, eps, b, 2);
        TexCoord2D tc;
        m.map2D(b, tc);
        double fdS = wrapDiff(double(tc.s[1]) - tc.s[2], sPeriodic) / (2 * lambda);
        double fdT = wrapDiff(double(tc.t[1]) - tc.t[2], tPeriodic) / (2 * lambda);
        INFO(what << " at (u, v) = (" << pr.u << ", " << pr.v << "), direction (" << pr.a << ", " << pr.b << ")");
        // Float (s, t) limit the finite difference to ~1e-7 / (2λ) absolute.
        double tolS = 2e-3 * std::abs(fdS) + 3e-6, tolT = 2e-3 * std::abs(fdT) + 3e-6;
        CHECK(std::abs(tc.dsdx[0] - fdS) <= tolS);
        CHECK(std::abs(tc.dtdx[0] - fdT) <= tolT);
        CHECK(std::isfinite(tc.dsdy[0]));
        CHECK(std::isfinite(tc.dtdy[0]));
    }
}

std::vector<Probe> spherePoints() {
    std::vector<Probe> v;
    const double us[] = {0.0, 1e-4, 0.13, 0.37, 0.5 - 1e-4, 0.5, 0.5 + 1e-4, 0.71, 1 - 1e-4};
    const double vs[] = {2e-3, 0.01, 0.2, 0.5, 0.77, 0.99, 1 - 2e-3};
    const double dirs[][2] = {{1, 0}, {0, 1}, {0.6, -0.8}, {-0.3, 0.2}};
    for (double u : us)
        for (double vv : vs)
            for (auto& d : dirs) v.push_back({u, vv, d[0], d[1]});
    return v;
}

}  // namespace

TEST_CASE("Transform::inverse: the closed-form inverse of a rotation, scale and translation; singular ones refused") {
    // M = T(t)·R·S: its inverse is S⁻¹·Rᵀ·T(−t) (closed form, not elimination).
    const Vec3 t{1.5, -2, 0.25}, sc{2, 0.5, 4};
    const Transform r = Transform::rotate(37, {1, 2, -0.5});
    const Transform m = Transform::translate(t) * r * Transform::scale(sc);
    Transform rt;  // the rotation's transpose
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) rt.at(i, j) = r.at(j, i);
    const Transform expected = Transform::scale({1 / sc.x, 1 / sc.y, 1 / sc.z}) * rt * Transform::translate({-t.x, -t.y, -t.z});
    Transform inv;
    REQUIRE(m.inverse(inv));
    for (int k = 0; k < 16; ++k) CHECK(inv.m[size_t(k)] == doctest::Approx(expected.m[size_t(k)]).epsilon(1e-12));
    CHECK(!Transform::scale({1, 0, 1}).inverse(inv));  // a Scale by 0
    Transform nan;
    nan.m[5] = std::numeric_limits<double>::quiet_NaN();
    CHECK(!nan.inverse(inv));
    // A permutation needs the pivot search (a zero on the diagonal): exact.
    Transform swap;
    swap.m = {0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    REQUIRE(swap.inverse(inv));
    CHECK(inv.m == swap.m);
}

TEST_CASE("uv mapping derivatives equal finite differences") {
    Surface plane;
    auto m = mappingFrom(R"({"type": "mapping", "kind": "uv", "uscale": 8, "vscale": -3, "udelta": 0.25, "vdelta": 7})");
    std::vector<Probe> pts;
    for (double u : {-2.0, 0.0, 0.3, 1.7})
        for (double v : {-1.0, 0.5, 3.2}) pts.push_back({u, v, 0.7, -0.4});
    checkAgainstFiniteDifferences(*m, plane, pts, false, false, "uv");
}

TEST_CASE("spherical mapping derivatives equal finite differences, near the poles and across the seam") {
    Surface sphere;
    sphere.shape = Shape::Sphere;
    auto m = mappingFrom(R"({"type": "mapping", "kind": "spherical"})");
    checkAgainstFiniteDifferences(*m, sphere, spherePoints(), false, true, "spherical");
    // A rotated mapping: the poles and the seam move, the check still holds.
    auto r = mappingFrom(
        R"({"type": "mapping", "kind": "spherical", "transform": [{"rotate": {"angle": 35, "axis": [1, 2, 0.5]}}, {"translate": [0, 0, 0.1]}]})");
    checkAgainstFiniteDifferences(*r, sphere, spherePoints(), false, true, "rotated spherical");
}

TEST_CASE("spherical latlong layout: longitude on s, latitude on t (north pole at t = 1), derivatives too") {
    Surface sphere;
    sphere.shape = Shape::Sphere;
    auto ll = mappingFrom(R"({"type": "mapping", "kind": "spherical", "layout": "latlong"})");
    // s is now the periodic one.
    checkAgainstFiniteDifferences(*ll, sphere, spherePoints(), true, false, "latlong spherical");
    auto pb = mappingFrom(R"({"type": "mapping", "kind": "spherical"})");
    // The sphere's own (u, v) is (φ/2π, 1 − θ/π), so on the untransformed
    // sphere latlong (s, t) must be (u, v) — the definition of an
    // equirectangular image baked on the sphere's grid — and pbrt's (θ/π,
    // φ/2π) is its transpose with t flipped.
    std::vector<Probe> pts = spherePoints();
    SampleBatch b;
    b.resize(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) fill(sphere, pts[i].u, pts[i].v, pts[i].a, pts[i].b, 1e-3, b, i);
    TexCoord2D a, c;
    ll->map2D(b, a);
    pb->map2D(b, c);
    for (size_t i = 0; i < pts.size(); ++i) {
        INFO("(u, v) = (" << pts[i].u << ", " << pts[i].v << ")");
        CHECK(std::abs(a.s[i] - pts[i].u) < 1e-6);
        CHECK(std::abs(a.t[i] - pts[i].v) < 1e-6);
        CHECK(a.s[i] == c.t[i]);
        CHECK(a.t[i] == float(1 - double(c.s[i])));
        CHECK(a.dsdx[i] == c.dtdx[i]);
        CHECK(a.dsdy[i] == c.dtdy[i]);
        CHECK(a.dtdx[i] == -c.dsdx[i]);
        CHECK(a.dtdy[i] == -c.dsdy[i]);
    }
}

TEST_CASE("cylindrical mapping derivatives equal finite differences, on both sides of the seam") {
    Surface cyl;
    cyl.shape = Shape::Cylinder;
    auto m = mappingFrom(R"({"type": "mapping", "kind": "cylindrical"})");
    // The atan2 seam of the cylindrical mapping is at u = 0.5 (φ = π).
    checkAgainstFiniteDifferences(*m, cyl, spherePoints(), true, false, "cylindrical");
    Surface sphere;
    sphere.shape = Shape::Sphere;
    checkAgainstFiniteDifferences(*m, sphere, spherePoints(), true, false, "cylindrical on a sphere");
}

TEST_CASE("planar mapping derivatives equal finite differences") {
    Surface sphere;
    sphere.shape = Shape::Sphere;
    auto m = mappingFrom(R"({"type": "mapping", "kind": "planar", "v1": [1, 0.5, 0], "v2": [0, -1, 2], "udelta": 3})");
    checkAgainstFiniteDifferences(*m, sphere, spherePoints(), false, false, "planar");
}

TEST_CASE("solid mapping differentials equal finite differences of the transformed point") {
    Surface sphere;
    sphere.shape = Shape::Sphere;
    auto m = solidFrom(R"({"type": "mapping", "kind": "solid", "transform": [{"scale": [2, 3, 4]}, {"rotate": {"angle": 20, "axis": [0, 0, 1]}}, {"translate": [1e6, 0, 0]}]})");
    for (const Probe& pr : spherePoints()) {
        const double eps = 1e-3, lambda = 0.5;
        SampleBatch b;
        b.resize(3);
        fill(sphere, pr.u, pr.v, pr.a, pr.b, eps, b, 0);
        fill(sphere, pr.u + lambda * eps * pr.a, pr.v + lambda * eps * pr.b, pr.a, pr.b, eps, b, 1);
        fill(sphere, pr.u - lambda * eps * pr.a, pr.v - lambda * eps * pr.b, pr.a, pr.b, eps, b, 2);
        TexCoord3D tc;
        m->map3D(b, tc);
        double fd[3] = {(tc.p.x[1] - tc.p.x[2]) / (2 * lambda), (tc.p.y[1] - tc.p.y[2]) / (2 * lambda),
                        (tc.p.z[1] - tc.p.z[2]) / (2 * lambda)};
        float an[3] = {tc.dpdx.x[0], tc.dpdx.y[0], tc.dpdx.z[0]};
        for (int k = 0; k < 3; ++k) CHECK(std::abs(an[k] - fd[k]) <= 1e-3 * std::abs(fd[k]) + 1e-7);
    }
}

TEST_CASE("spherical mapping is finite exactly at the poles and at the centre") {
    auto m = mappingFrom(R"({"type": "mapping", "kind": "spherical"})");
    SampleBatch b;
    b.resize(3);
    double zs[3] = {1, -1, 0};
    for (size_t i = 0; i < 3; ++i) {
        b.p.x[i] = 0;
        b.p.y[i] = 0;
        b.p.z[i] = zs[i];
        b.dpdx.x[i] = 0.01f;
        b.dpdx.y[i] = 0.02f;
        b.dpdx.z[i] = 0;
        b.dpdy.x[i] = b.dpdy.y[i] = b.dpdy.z[i] = 0;
    }
    TexCoord2D tc;
    m->map2D(b, tc);
    for (size_t i = 0; i < 3; ++i) {
        CHECK(std::isfinite(tc.s[i]));
        CHECK(std::isfinite(tc.t[i]));
        CHECK(std::isfinite(tc.dsdx[i]));
        CHECK(std::isfinite(tc.dtdx[i]));
        // At a pole the footprint covers every longitude: |dt/dx| is one period.
        if (i < 2) CHECK(std::abs(tc.dtdx[i]) == doctest::Approx(1.0));
    }
    // At the north pole s = θ/π = 0, and moving 0.0224 sideways changes θ by 0.0224.
    CHECK(tc.s[0] == doctest::Approx(0.0));
    CHECK(tc.dsdx[0] == doctest::Approx(std::hypot(0.01, 0.02) / M_PI).epsilon(1e-5));
}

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

namespace {

/// Bakes the centre quarter of `cg` (every output as float), with the batch
/// fields its program does not read poisoned or not.
std::vector<std::vector<uint8_t>> bakeCentre(texbake::CompiledGraph& cg, bool poison, bool reference = false) {
    for (auto& o : cg.outputs) {
        o.dtype = texbake::DType::Float;
        o.srgb = false;
    }
    texbake::BakeOptions bo;
    bo.threads = 1;
    bo.reference = reference;
    bo.spp = 4;
    bo.x0 = cg.scene.width / 4;
    bo.x1 = cg.scene.width * 3 / 4;
    bo.y0 = cg.scene.height / 4;
    bo.y1 = cg.scene.height * 3 / 4;
    texbake::setPoisonUnreadFields(poison);
    std::vector<std::vector<uint8_t>> bytes;
    try {
        for (auto& im : texbake::bake(cg, bo)) bytes.push_back(im.bytes);
    } catch (...) {
        texbake::setPoisonUnreadFields(false);
        throw;
    }
    texbake::setPoisonUnreadFields(false);
    return bytes;
}

/// Reads b.u but says it reads nothing: what the check must catch.
class UndeclaredRead final : public texbake::TextureNode {
  public:
    explicit UndeclaredRead(unsigned says) : says_(says) {}
    unsigned reads() const override { return says_; }
    void eval(texbake::EvalContext&, const texbake::SampleBatch& b, texbake::Channels out) const override {
        for (size_t i = 0; i < b.n; ++i) out.c[0][i] = float(b.u[i]);
    }

  private:
    unsigned says_;
};

}  // namespace

TEST_CASE("every example and bench graph reads only the batch fields its nodes declare") {
    // The bake fills only the fields the program's nodes say they read
    // (TextureNode::reads); the others are left as they were. A node that
    // reads a field it did not declare would see stale values there. The
    // check: every graph of data/examples and data/bench baked (its centre
    // quarter, float) with the undeclared fields filled with NaN gives the
    // same bytes as the bake that skips them. A node that reads an
    // undeclared field gets NaN in the first and some other value in the
    // second — the control below shows the check catches it.
    size_t graphs = 0, narrowed = 0;
    for (const char* folder : {"data/examples", "data/bench"})
        for (const auto& entry : std::filesystem::directory_iterator(testing::sourcePath(folder))) {
            if (entry.path().extension() != ".json") continue;
            CAPTURE(entry.path().string());
            const texbake::Graph g =
                texbake::Graph::parse(testing::slurp(entry.path()), entry.path().string(), entry.path().parent_path());
            auto skip = texbake::compile(g), poisoned = texbake::compile(g);
            CHECK(bakeCentre(*skip, false) == bakeCentre(*poisoned, true));
            ++graphs;
            narrowed += skip->program->reads() != texbake::kAllFields;
        }
    MESSAGE(graphs << " graphs, " << narrowed << " of them read fewer than all fields");
    CHECK(graphs >= 30);
    CHECK(narrowed >= 10);

    // What a solid-mapped fbm reads: the point and its differentials only.
    auto fbm = texbake::compile(testing::graphFromText(
        R"({"version": 1, "resolution": [64, 48], "nodes": {"f": {"type": "fbm",
            "mapping": {"type": "mapping", "kind": "solid"}}}, "outputs": [{"node": "f", "file": "f.exr"}]})"));
    CHECK(fbm->program->reads() == (texbake::kFieldP | texbake::kFieldDpdxy));

    // Without the octave clamp (aamode none, and every --reference bake) a
    // noise node reads the point only: every sample has every octave. The
    // same check on such graphs — noise on the plane's grid, and through a
    // camera onto the sphere — and on the noise examples' reference bakes.
    for (const char* nodes :
         {R"("f": {"type": "fbm", "aamode": "none", "mapping": {"type": "mapping", "kind": "solid", "transform": [{"scale": 3}]}})",
          R"("f": {"type": "windy", "aamode": "none", "mapping": {"type": "mapping", "kind": "solid"}})",
          R"("f": {"type": "wrinkled", "aamode": "none", "octaves": 5, "mapping": {"type": "mapping", "kind": "solid", "transform": [{"rotate": {"angle": 30, "axis": [1, 1, 0]}}]}})"})
        for (const char* scene : {"", R"("surface": {"shape": "sphere"}, "camera": {"type": "perspective", "eye": [2.2, 0.4, 2.2], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov": 45},)"}) {
            const std::string text = std::string(R"({"version": 1, "resolution": [64, 48], )") + scene +
                                     R"("nodes": {)" + nodes + R"(}, "outputs": [{"node": "f", "file": "f.exr"}]})";
            CAPTURE(text);
            auto skip = texbake::compile(testing::graphFromText(text)), poisoned = texbake::compile(testing::graphFromText(text));
            CHECK(skip->program->reads() == texbake::kFieldP);
            CHECK(bakeCentre(*skip, false) == bakeCentre(*poisoned, true));
        }
    for (const char* example : {"fbm_seeds", "windy_plane", "wrinkled_swatch"}) {
        CAPTURE(example);
        const std::filesystem::path path = testing::sourcePath(std::string("data/examples/") + example + ".json");
        const texbake::Graph g = texbake::Graph::parse(testing::slurp(path), path.string(), path.parent_path());
        texbake::CompileOptions co;
        co.reference = true;
        auto skip = texbake::compile(g, co), poisoned = texbake::compile(g, co);
        CHECK(bakeCentre(*skip, false, true) == bakeCentre(*poisoned, true, true));
    }

    // The control: a node reading u while it declares nothing differs from
    // the same node declaring u (here under both the skipping bake and the
    // poisoned one), so a wrong declaration fails the check above.
    auto withNode = [&](unsigned says) {
        auto cg = texbake::compile(testing::graphFromText(
            R"({"version": 1, "resolution": [64, 48], "nodes": {"c": {"type": "constant", "value": 0.5}}, "outputs": [{"node": "c", "file": "f.exr"}]})"));
        cg->program = std::make_unique<texbake::Program>();
        cg->program->addRoot(cg->program->addStep(std::make_unique<UndeclaredRead>(says), "/nodes/u"));
        return cg;
    };
    auto honest = withNode(texbake::kFieldUV), lying = withNode(0);
    const auto want = bakeCentre(*honest, false);
    CHECK(bakeCentre(*honest, true) == want);
    CHECK(bakeCentre(*lying, true) != want);
    CHECK(bakeCentre(*lying, false) != want);
}

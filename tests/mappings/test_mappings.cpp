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

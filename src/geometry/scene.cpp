// The synthetic surfaces, the bake grid and the perspective camera with ray
// differentials. Conventions are docs/format.md's: raster y runs down, the
// bake grid's v = 0 is the bottom row.

#include "texbake/scene.h"
#include "core/sample_batch.h"
#include "geometry/curved.h"

#include "geometry/camera.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <type_traits>

namespace texbake {

namespace {

void store(Vec3Array<float>& a, size_t i, const Vec3& v) {
    a.x[i] = float(v.x);
    a.y[i] = float(v.y);
    a.z[i] = float(v.z);
}

}  // namespace

void SampleBatch::resize(size_t count) {
    n = count;
    forEachArray(*this, *this, [count](auto&, auto& v) { v.resize(count); });
}

namespace {
std::atomic<bool> gPoisonUnread{false};
}  // namespace

void setPoisonUnreadFields(bool on) { gPoisonUnread = on; }
bool poisonUnreadFieldsOn() { return gPoisonUnread; }

void poisonUnreadFields(SampleBatch& b, unsigned reads) {
    auto nan = [&](auto& array) {
        using T = typename std::decay_t<decltype(array)>::value_type;
        std::fill_n(array.data(), b.n, std::numeric_limits<T>::quiet_NaN());
    };
    auto nan3 = [&](auto& a) {
        nan(a.x);
        nan(a.y);
        nan(a.z);
    };
    if (!(reads & kFieldP)) nan3(b.p);
    if (!(reads & kFieldNormal)) nan3(b.nrm);
    if (!(reads & kFieldDpduv)) nan3(b.dpdu), nan3(b.dpdv);
    if (!(reads & kFieldDnduv)) nan3(b.dndu), nan3(b.dndv);
    if (!(reads & kFieldDpdxy)) nan3(b.dpdx), nan3(b.dpdy);
    if (!(reads & kFieldUV)) nan(b.u), nan(b.v);
    if (!(reads & kFieldDuvdxy)) nan(b.dudx), nan(b.dudy), nan(b.dvdx), nan(b.dvdy);
    if (!(reads & kFieldCoverage)) nan(b.coverage);
}

SurfacePoint Surface::at(double u, double v) const {
    SurfacePoint s;
    switch (shape) {
        case Shape::Plane:
            s.p = {u, v, 0};
            s.n = {0, 0, 1};
            s.dpdu = {1, 0, 0};
            s.dpdv = {0, 1, 0};
            break;
        case Shape::Sphere: curved::sphereAt<trig::sinCosD>(radius, u, v, s); break;
        case Shape::Cylinder: curved::cylinderAt<trig::sinCosD>(radius, zmin, zmax, u, v, s); break;
    }
    return s;
}

namespace {

/// The bake grid on the sphere or the cylinder: (u, v) from the raster,
/// dp from dpdu and dpdv.
void bakeGridOnSurface(const Surface& surface, const double* rx, const double* ry, const uint32_t* pixel, size_t n,
                       double footprint, double W, double H, SampleBatch& b) {
    const double dudx = footprint / W, dvdy = -footprint / H;
    for (size_t i = 0; i < n; ++i) {
        const double u = rx[i] / W, v = 1 - ry[i] / H;
        const SurfacePoint sp = surface.at(u, v);
        b.pixel[i] = pixel[i];
        b.hit[i] = 1;
        b.p.x[i] = sp.p.x;
        b.p.y[i] = sp.p.y;
        b.p.z[i] = sp.p.z;
        store(b.nrm, i, sp.n);
        store(b.dpdu, i, sp.dpdu);
        store(b.dpdv, i, sp.dpdv);
        store(b.dndu, i, sp.dndu);
        store(b.dndv, i, sp.dndv);
        store(b.dpdx, i, sp.dpdu * dudx);
        store(b.dpdy, i, sp.dpdv * dvdy);
        b.u[i] = u;
        b.v[i] = v;
        b.dudx[i] = float(dudx);
        b.dudy[i] = 0;
        b.dvdx[i] = 0;
        b.dvdy[i] = float(dvdy);
    }
}

}  // namespace

size_t Scene::generate(const double* rx, const double* ry, const uint32_t* pixel, size_t n, double footprint,
                       SampleBatch& b, float* coverage, unsigned fields) const {
    b.resize(n);
    const double W = width, H = height;
    if (!camera) {
        if (surface.shape == Shape::Plane)
            // The bake grid on the plane: the general loop below with at(u, v)
            // = (u, v, 0) substituted, per instruction set. Same values.
            cameraKernels().grid(rx, ry, pixel, n, footprint, W, H, b, fields);
        else
            bakeGridOnSurface(surface, rx, ry, pixel, n, footprint, W, H, b);
        if (coverage) std::fill_n(coverage, n, 1.0f);  // every sample on the surface
        if (fields & kFieldCoverage) std::fill_n(b.coverage.data(), n, 1.0f);
        return 0;
    }
    const size_t across = cameraKernels().run(CameraFrame(*camera, W, H), surface, rx, ry, pixel, n, footprint, b, coverage);
    // The coverage node's field: the shares, or (no coverage asked for: the
    // reference's point samples) 1 on the surface.
    if (fields & kFieldCoverage)
        for (size_t i = 0; i < n; ++i) b.coverage[i] = coverage ? coverage[i] : (b.hit[i] ? 1.0f : 0.0f);
    return across;
}

void Scene::generateAtUV(double u, double v, SampleBatch& b) const {
    b.resize(1);
    double px = std::clamp(std::floor(u * width), 0.0, width - 1.0);
    double py = std::clamp(std::floor((1 - v) * height), 0.0, height - 1.0);
    b.pixel[0] = uint32_t(py * width + px);
    b.hit[0] = 1;
    SurfacePoint sp = surface.at(u, v);
    double dudx = 1.0 / width, dvdy = -1.0 / height;
    b.p.x[0] = sp.p.x;
    b.p.y[0] = sp.p.y;
    b.p.z[0] = sp.p.z;
    store(b.nrm, 0, sp.n);
    store(b.dpdu, 0, sp.dpdu);
    store(b.dpdv, 0, sp.dpdv);
    store(b.dndu, 0, sp.dndu);
    store(b.dndv, 0, sp.dndv);
    store(b.dpdx, 0, sp.dpdu * dudx);
    store(b.dpdy, 0, sp.dpdv * dvdy);
    b.u[0] = u;
    b.v[0] = v;
    b.dudx[0] = float(dudx);
    b.dudy[0] = 0;
    b.dvdx[0] = 0;
    b.dvdy[0] = float(dvdy);
}

}  // namespace texbake

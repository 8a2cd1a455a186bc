#pragma once
// The per-sample formulation of texbake's camera and bake-grid geometry, as
// src/geometry/scene.cpp had it before its loops were restructured for
// vectorisation: one sample at a time, Surface::at, Surface::intersect and
// leastSquaresUV called per sample, branches where the maths has them
// (pbrt-v4's ray differentials against the tangent plane, then least
// squares for du/dv). tests/test_mappings.cpp holds Scene::generate to it bit
// for bit on every shape, hits and misses, poles and grazing rays.

#include <algorithm>
#include <cmath>

#include "texbake/scene.h"
#include "core/sample_batch.h"

namespace reference {

using namespace texbake;

inline void storeRef(Vec3Array<float>& a, size_t i, const Vec3& v) {
    a.x[i] = float(v.x);
    a.y[i] = float(v.y);
    a.z[i] = float(v.z);
}

inline void generateScalar(const Scene& scene, const double* rx, const double* ry, const uint32_t* pixel, size_t n,
                           double footprint, SampleBatch& b) {
    const Surface& surface = scene.surface;
    const auto& camera = scene.camera;
    b.resize(n);
    const double W = scene.width, H = scene.height;
    constexpr double kPi = 3.14159265358979323846;
    (void)kPi;
    Vec3 forward, right, upc;
    double kx = 0, ky = 0;
    if (camera) {
        forward = normalize(camera->lookAt - camera->eye);
        right = normalize(cross(forward, camera->up));
        upc = cross(right, forward);
        double tanHalf = std::tan(camera->fovDegrees * kPi / 360.0);
        kx = tanHalf * std::max(W / H, 1.0);
        ky = tanHalf * std::max(H / W, 1.0);
    }
    for (size_t i = 0; i < n; ++i) {
        b.pixel[i] = pixel[i];
        double u, v, dudx, dudy, dvdx, dvdy;
        Vec3 dpdx, dpdy;
        SurfacePoint sp;
        bool hit = true;
        if (!camera) {
            u = rx[i] / W;
            v = 1 - ry[i] / H;
            dudx = footprint / W;
            dvdy = -footprint / H;
            dudy = dvdx = 0;
            sp = surface.at(u, v);
            dpdx = sp.dpdu * dudx;
            dpdy = sp.dpdv * dvdy;
        } else {
            auto dirAt = [&](double x, double y) {
                double sx = (2 * x / W - 1) * kx, sy = (1 - 2 * y / H) * ky;
                return forward + right * sx + upc * sy;
            };
            Vec3 d = dirAt(rx[i], ry[i]);
            hit = surface.intersect(camera->eye, d, u, v);
            if (hit) {
                sp = surface.at(u, v);
                // Offset rays one footprint over, against the tangent plane at p.
                auto offset = [&](const Vec3& dir) {
                    double denom = dot(sp.n, dir);
                    double t = dot(sp.n, sp.p - camera->eye) / denom;
                    Vec3 q = camera->eye + dir * t;
                    Vec3 dp = q - sp.p;
                    return std::isfinite(t) && isFinite(dp) ? dp : Vec3{};
                };
                dpdx = offset(dirAt(rx[i] + footprint, ry[i]));
                dpdy = offset(dirAt(rx[i], ry[i] + footprint));
                leastSquaresUV(sp.dpdu, sp.dpdv, dpdx, dudx, dvdx);
                leastSquaresUV(sp.dpdu, sp.dpdv, dpdy, dudy, dvdy);
                // Keep dp consistent with the clamp applied to du/dv.
                auto clampVec = [](Vec3 x) {
                    for (double* c : {&x.x, &x.y, &x.z}) *c = std::clamp(*c, -1e8, 1e8);
                    return x;
                };
                dpdx = clampVec(dpdx);
                dpdy = clampVec(dpdy);
            } else {
                u = v = 0;
                sp = SurfacePoint{{0, 0, 0}, {0, 0, 1}, {0, 0, 0}, {0, 0, 0}};
                dudx = dudy = dvdx = dvdy = 0;
                dpdx = dpdy = {};
            }
        }
        b.hit[i] = hit;
        b.p.x[i] = sp.p.x;
        b.p.y[i] = sp.p.y;
        b.p.z[i] = sp.p.z;
        storeRef(b.nrm, i, sp.n);
        storeRef(b.dpdu, i, sp.dpdu);
        storeRef(b.dpdv, i, sp.dpdv);
        storeRef(b.dndu, i, sp.dndu);
        storeRef(b.dndv, i, sp.dndv);
        storeRef(b.dpdx, i, dpdx);
        storeRef(b.dpdy, i, dpdy);
        b.u[i] = u;
        b.v[i] = v;
        b.dudx[i] = float(dudx);
        b.dudy[i] = float(dudy);
        b.dvdx[i] = float(dvdx);
        b.dvdy[i] = float(dvdy);
    }
}

}  // namespace reference

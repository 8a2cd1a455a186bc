#pragma once
// The per-sample formulation of texbake's camera and bake-grid geometry, as
// src/geometry/scene.cpp had it before its loops were restructured for
// vectorisation, and the only copy of its intersection and least squares
// now: one sample at a time, Surface::at, the ray hit (intersect here) and
// leastSquaresUV called per sample, branches where the maths has them
// (pbrt-v4's ray differentials against the tangent plane, then least
// squares for du/dv). tests/geometry/test_camera.cpp holds Scene::generate to it bit
// for bit on every shape, hits and misses, poles and grazing rays.

#include <algorithm>
#include <cmath>

#include "geometry/curved.h"
#include "texbake/scene.h"
#include "core/sample_batch.h"

namespace reference {

using namespace texbake;

inline void storeRef(Vec3Array<float>& a, size_t i, const Vec3& v) {
    a.x[i] = float(v.x);
    a.y[i] = float(v.y);
    a.z[i] = float(v.z);
}

constexpr double kPi = 3.14159265358979323846;


/// Nearest hit of the ray o + t·d, t > 0: fills (u, v). False on a miss.
inline bool intersect(const Surface& surface, const Vec3& o, const Vec3& d, double& u, double& v) {
    const double radius = surface.radius, zmin = surface.zmin, zmax = surface.zmax;
    switch (surface.shape) {
        case Shape::Plane: {
            if (d.z == 0) return false;
            double t = -o.z / d.z;
            if (!(t > 0) || !std::isfinite(t)) return false;
            Vec3 p = o + d * t;
            if (!isFinite(p)) return false;
            u = p.x;
            v = p.y;
            return true;
        }
        case Shape::Sphere: {
            // |o + t d|² = r²; the numerically stable form of the quadratic roots.
            double a = dot(d, d), b = 2 * dot(o, d), c = dot(o, o) - radius * radius;
            double disc = b * b - 4 * a * c;
            if (!(disc >= 0) || a == 0) return false;
            double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
            double t0 = q / a, t1 = c / q;
            if (t0 > t1) std::swap(t0, t1);
            double t = t0 > 0 ? t0 : t1;
            if (!(t > 0) || !std::isfinite(t)) return false;
            Vec3 p = o + d * t;
            u = curved::uFrom(p.x, p.y);
            v = curved::sphereV(p.z, radius);
            return true;
        }
        case Shape::Cylinder: {
            double a = d.x * d.x + d.y * d.y, b = 2 * (o.x * d.x + o.y * d.y),
                   c = o.x * o.x + o.y * o.y - radius * radius;
            double disc = b * b - 4 * a * c;
            if (!(disc >= 0) || a == 0) return false;
            double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
            double ts[2] = {q / a, q != 0 ? c / q : q / a};
            if (ts[0] > ts[1]) std::swap(ts[0], ts[1]);
            for (double t : ts) {
                if (!(t > 0) || !std::isfinite(t)) continue;
                Vec3 p = o + d * t;
                if (p.z < std::min(zmin, zmax) || p.z > std::max(zmin, zmax)) continue;
                u = curved::uFrom(p.x, p.y);
                v = curved::cylinderV(p.z, zmin, zmax);
                return true;
            }
            return false;
        }
    }
    return false;
}

/// Solves [dpdu dpdv]·(du, dv) = dp in the least-squares sense (pbrt-v4's
/// approach): results clamped to ±1e8, non-finite results become 0.
inline void leastSquaresUV(const Vec3& dpdu, const Vec3& dpdv, const Vec3& dp, double& du, double& dv) {
    double a = dot(dpdu, dpdu), b = dot(dpdu, dpdv), c = dot(dpdv, dpdv);
    double ru = dot(dpdu, dp), rv = dot(dpdv, dp);
    double det = a * c - b * b;
    if (std::isfinite(det) && det > 1e-12 * a * c && det > 0) {
        du = (c * ru - b * rv) / det;
        dv = (a * rv - b * ru) / det;
    } else if (a >= c && a > 0) {
        // Degenerate (a pole, or parallel partials): solve along the longer one.
        du = ru / a;
        dv = 0;
    } else if (c > 0) {
        du = 0;
        dv = rv / c;
    } else {
        du = dv = 0;
    }
    auto clean = [](double x) { return std::isfinite(x) ? std::clamp(x, -1e8, 1e8) : 0.0; };
    du = clean(du);
    dv = clean(dv);
}

inline void generateScalar(const Scene& scene, const double* rx, const double* ry, const uint32_t* pixel, size_t n,
                           double footprint, SampleBatch& b) {
    const Surface& surface = scene.surface;
    const auto& camera = scene.camera;
    b.resize(n);
    const double W = scene.width, H = scene.height;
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
            hit = intersect(surface, camera->eye, d, u, v);
            if (hit) {
                sp = surface.at(u, v);
                // The derivative of the ray's hit on the tangent plane at p
                // as the raster point moves one footprint: q(s) = e + (d + s·a)·t(s)
                // with t(s) = n·(p − e)/n·(d + s·a) gives dq/ds = t·(a − d·(n·a)/(n·d)).
                double inv = 1 / dot(sp.n, d);
                double t = dot(sp.n, sp.p - camera->eye) * inv;
                auto step = [&](const Vec3& a) {
                    Vec3 dp = (a - d * (dot(sp.n, a) * inv)) * t;
                    return std::isfinite(t) && isFinite(dp) ? dp : Vec3{};
                };
                double gx = 2 * footprint / W * kx, gy = -2 * footprint / H * ky;
                dpdx = step(right * gx);
                dpdy = step(upc * gy);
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
                sp = SurfacePoint{{0, 0, 0}, {0, 0, 1}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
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

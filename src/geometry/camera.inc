// The camera loops of src/geometry/camera.h, built once per instruction
// set (texbake_isa_family in CMakeLists.txt: TEXBAKE_KERNEL_NS and
// TEXBAKE_KERNEL_ISA defined, the build's flags from cmake/texbakeIsa.cmake).

#include <algorithm>
#include <cmath>

#include "core/coverage.h"
#include "core/finite.h"
#include "geometry/curved.h"
#include "geometry/camera.h"

namespace texbake {
namespace TEXBAKE_KERNEL_NS {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Samples per pass: the temporaries live on the stack (no allocation, no
// per-thread buffers).
constexpr size_t kChunk = 64;

// The loops below compute what the per-sample formulation (Surface::
// intersect, Surface::at, the tangent-plane derivatives, leastSquaresUV) computes, with the
// same operations on the same operands, but with selects where it branches
// (a division whose operands are selected first, so a branchy formula costs
// one division, not one per branch), so the compiler vectorises them; the
// test "the camera loops give the bits of the per-sample formulation" holds
// them to it. Divisions are the cost here (17 per sample once, 4 now on the
// plane: the image-plane x and y, the hit, and one 1/(n·d) for both
// derivatives), and the plane's constant partials fold at compile time.

inline double clampLimit(double x) { return x < -1e8 ? -1e8 : (1e8 < x ? 1e8 : x); }  // std::clamp(x, -1e8, 1e8)
inline double cleanLimit(double x) { return finiteD(x) ? clampLimit(x) : 0.0; }

/// leastSquaresUV with its branches as selects.
inline void leastSquares(double pux, double puy, double puz, double pvx, double pvy, double pvz, double dx, double dy,
                         double dz, double& du, double& dv) {
    const double a = pux * pux + puy * puy + puz * puz, b = pux * pvx + puy * pvy + puz * pvz,
                 c = pvx * pvx + pvy * pvy + pvz * pvz;
    const double ru = pux * dx + puy * dy + puz * dz, rv = pvx * dx + pvy * dy + pvz * dz;
    const double det = a * c - b * b;
    const bool full = finiteD(det) && det > 1e-12 * a * c && det > 0;
    const bool alongU = !full && a >= c && a > 0, alongV = !full && !alongU && c > 0;
    // full: (c·ru − b·rv)/det and (a·rv − b·ru)/det; along u: ru/a and 0;
    // along v: 0 and rv/c; neither: 0 and 0.
    const double u = (full || alongU) ? (full ? c * ru - b * rv : ru) / (full ? det : a) : 0.0;
    const double v = (full || alongV) ? (full ? a * rv - b * ru : rv) / (full ? det : c) : 0.0;
    du = cleanLimit(u);
    dv = cleanLimit(v);
}

/// The derivative of the hit on the tangent plane at p (normal n) as the ray
/// direction d moves by a (the change of direction over the step): with
/// q(s) = e + (d + s·a)·t(s), t(s) = n·(p − e)/n·(d + s·a), dq/ds at s = 0 is
/// t·(a − d·(n·a)/(n·d)); 0 where it is not finite (a ray parallel to the plane).
inline void tangentStep(double t, double inv, double nx, double ny, double nz, double dx, double dy, double dz,
                        double ax, double ay, double az, double& ox, double& oy, double& oz) {
    const double k = (nx * ax + ny * ay + nz * az) * inv;
    const double qx = (ax - dx * k) * t, qy = (ay - dy * k) * t, qz = (az - dz * k) * t;
    const bool ok = finiteD(t) && finiteD(qx) && finiteD(qy) && finiteD(qz);
    ox = ok ? qx : 0.0;
    oy = ok ? qy : 0.0;
    oz = ok ? qz : 0.0;
}

/// The image-plane coordinates of a chunk's rays (CameraFrame's sx, sy).
struct ChunkRays {
    double sx0[kChunk], sy0[kChunk];
};

inline void direction(const CameraFrame& c, double sx, double sy, double& dx, double& dy, double& dz) {
    dx = c.fx + c.rx * sx + c.ux * sy;
    dy = c.fy + c.ry * sx + c.uy * sy;
    dz = c.fz + c.rz * sx + c.uz * sy;
}

/// The surface at the hit points of one chunk, in double, as Surface::at gives it.
struct ChunkPoints {
    double px[kChunk], py[kChunk], pz[kChunk], nx[kChunk], ny[kChunk], nz[kChunk];
    double pux[kChunk], puy[kChunk], puz[kChunk], pvx[kChunk], pvy[kChunk], pvz[kChunk];
    double nux[kChunk], nuy[kChunk], nuz[kChunk], nvx[kChunk], nvy[kChunk], nvz[kChunk];
    double u[kChunk], v[kChunk];
    uint8_t hit[kChunk];
};

/// The ray through image-plane point (sx, sy) against the sphere or the
/// (open) cylinder: whether it meets it, and the distance t along the
/// direction. The one formulation of the hit, for curvedHits' loop and for
/// the outline's sub-rays (curvedCoverage), so both decide alike.
template <bool kSphere>
inline bool curvedRoot(const CameraFrame& c, double rad, double zlo, double zhi, double sx, double sy, double& dx,
                       double& dy, double& dz, double& t) {
    constexpr bool sphere = kSphere;
    direction(c, sx, sy, dx, dy, dz);
    double a, bq, cq;
    if (sphere) {
        a = dx * dx + dy * dy + dz * dz;
        bq = 2 * (c.ex * dx + c.ey * dy + c.ez * dz);
        cq = c.ex * c.ex + c.ey * c.ey + c.ez * c.ez - rad * rad;
    } else {
        a = dx * dx + dy * dy;
        bq = 2 * (c.ex * dx + c.ey * dy);
        cq = c.ex * c.ex + c.ey * c.ey - rad * rad;
    }
    const double disc = bq * bq - 4 * a * cq;
    const double q = -0.5 * (bq + std::copysign(std::sqrt(disc), bq));
    const double t0 = q / a, t1 = sphere || q != 0 ? cq / q : t0;
    const double lo = t0 > t1 ? t1 : t0, hi = t0 > t1 ? t0 : t1;
    bool ok;
    if (sphere) {
        t = lo > 0 ? lo : hi;
        ok = t > 0 && finiteD(t);
    } else {
        const double zl = c.ez + dz * lo, zh = c.ez + dz * hi;
        const bool okLo = lo > 0 && finiteD(lo) && !(zl < zlo) && !(zl > zhi);
        const bool okHi = hi > 0 && finiteD(hi) && !(zh < zlo) && !(zh > zhi);
        t = okLo ? lo : hi;
        ok = okLo || okHi;
    }
    return disc >= 0 && a != 0 && ok;
}

/// Sample j of `from` into sample i of `to`.
inline void copyPoint(const ChunkPoints& from, size_t j, ChunkPoints& to, size_t i) {
    to.px[i] = from.px[j], to.py[i] = from.py[j], to.pz[i] = from.pz[j];
    to.nx[i] = from.nx[j], to.ny[i] = from.ny[j], to.nz[i] = from.nz[j];
    to.pux[i] = from.pux[j], to.puy[i] = from.puy[j], to.puz[i] = from.puz[j];
    to.pvx[i] = from.pvx[j], to.pvy[i] = from.pvy[j], to.pvz[i] = from.pvz[j];
    to.nux[i] = from.nux[j], to.nuy[i] = from.nuy[j], to.nuz[i] = from.nuz[j];
    to.nvx[i] = from.nvx[j], to.nvy[i] = from.nvy[j], to.nvz[i] = from.nvz[j];
    to.u[i] = from.u[j], to.v[i] = from.v[j];
    to.hit[i] = from.hit[j];
}

/// The sphere or the cylinder: the roots of the quadratic, then the angles
/// (atan2, acos) and Surface::at (sin, cos) by core/trig.h's polynomials,
/// both vectorised (libm's calls, one lane at a time, were half the cost).
template <bool kSphere>
__attribute__((always_inline)) inline void curvedHits(const CameraFrame& c, const Surface& surf, const ChunkRays& r, size_t m, ChunkPoints& s) {
    constexpr bool sphere = kSphere;
    const double rad = surf.radius, zlo = std::min(surf.zmin, surf.zmax), zhi = std::max(surf.zmin, surf.zmax);
    for (size_t i = 0; i < m; ++i) {
        double dx, dy, dz, t;
        s.hit[i] = curvedRoot<kSphere>(c, rad, zlo, zhi, r.sx0[i], r.sy0[i], dx, dy, dz, t);
        s.px[i] = c.ex + dx * t;
        s.py[i] = c.ey + dy * t;
        s.pz[i] = c.ez + dz * t;
    }
    auto store = [&s](size_t i, double u, double v, const SurfacePoint& sp) {
        s.u[i] = u, s.v[i] = v;
        s.px[i] = sp.p.x, s.py[i] = sp.p.y, s.pz[i] = sp.p.z;
        s.nx[i] = sp.n.x, s.ny[i] = sp.n.y, s.nz[i] = sp.n.z;
        s.pux[i] = sp.dpdu.x, s.puy[i] = sp.dpdu.y, s.puz[i] = sp.dpdu.z;
        s.pvx[i] = sp.dpdv.x, s.pvy[i] = sp.dpdv.y, s.pvz[i] = sp.dpdv.z;
        s.nux[i] = sp.dndu.x, s.nuy[i] = sp.dndu.y, s.nuz[i] = sp.dndu.z;
        s.nvx[i] = sp.dndv.x, s.nvy[i] = sp.dndv.y, s.nvz[i] = sp.dndv.z;
    };
    // Every lane, hit or not, with trig.h's polynomials, so that the loop
    // vectorises: a miss computes the point (1, 0, 0)'s values and takes
    // the background's geometry by selects; a hit at a point that is not
    // finite (a ray that overflowed) is done again below the per-sample way.
    double qx[kChunk], qy[kChunk], qz[kChunk];  // the hit points, kept for those lanes
    uint8_t good[kChunk];
    bool anyInfinite = false;
    for (size_t i = 0; i < m; ++i) {
        good[i] = s.hit[i] && finiteD(s.px[i]) && finiteD(s.py[i]) && finiteD(s.pz[i]);
        anyInfinite |= s.hit[i] && !good[i];
        qx[i] = s.px[i], qy[i] = s.py[i], qz[i] = s.pz[i];
    }
    const double zmin = surf.zmin, zmax = surf.zmax;
    // Vectorised at SSE2 too: inlined into cameraChunk, clang's cost model
    // keeps this loop scalar at SSE2, 1.27x slower on a constant sphere
    // (bench, side by side); its values are the same either way.
#if defined(__clang__) && !defined(__AVX2__)
#pragma clang loop vectorize(enable)
#endif
    for (size_t i = 0; i < m; ++i) {
        const bool g = good[i];
        const double x = g ? qx[i] : 1.0, y = g ? qy[i] : 0.0, z = g ? qz[i] : 0.0;
        const double u = curved::uFromFast(x, y);
        SurfacePoint sp;
        double v;
        if constexpr (kSphere) {
            v = curved::sphereV(z, rad);
            curved::sphereAt<trig::sinCosFast>(rad, u, v, sp);
        } else {
            v = curved::cylinderV(z, zmin, zmax);
            curved::cylinderAt<trig::sinCosFast>(rad, zmin, zmax, u, v, sp);
        }
        s.u[i] = g ? u : 0.0;
        s.v[i] = g ? v : 0.0;
        s.px[i] = g ? sp.p.x : 0.0, s.py[i] = g ? sp.p.y : 0.0, s.pz[i] = g ? sp.p.z : 0.0;
        s.nx[i] = g ? sp.n.x : 0.0, s.ny[i] = g ? sp.n.y : 0.0, s.nz[i] = g ? sp.n.z : 1.0;
        s.pux[i] = g ? sp.dpdu.x : 0.0, s.puy[i] = g ? sp.dpdu.y : 0.0, s.puz[i] = g ? sp.dpdu.z : 0.0;
        s.pvx[i] = g ? sp.dpdv.x : 0.0, s.pvy[i] = g ? sp.dpdv.y : 0.0, s.pvz[i] = g ? sp.dpdv.z : 0.0;
        s.nux[i] = g ? sp.dndu.x : 0.0, s.nuy[i] = g ? sp.dndu.y : 0.0, s.nuz[i] = g ? sp.dndu.z : 0.0;
        s.nvx[i] = g ? sp.dndv.x : 0.0, s.nvy[i] = g ? sp.dndv.y : 0.0, s.nvz[i] = g ? sp.dndv.z : 0.0;
    }
    if (!anyInfinite) return;
    for (size_t i = 0; i < m; ++i) {
        if (!s.hit[i] || (finiteD(qx[i]) && finiteD(qy[i]) && finiteD(qz[i]))) continue;
        const double u = curved::uFrom(qx[i], qy[i]);
        const double v = sphere ? curved::sphereV(qz[i], rad) : curved::cylinderV(qz[i], zmin, zmax);
        store(i, u, v, surf.at(u, v));
    }
}

/// curvedHits out of line, for the few samples the outline moves: a second
/// inlined copy in cameraChunk would only crowd the instruction cache.
template <bool kSphere>
__attribute__((noinline)) void curvedHitsApart(const CameraFrame& c, const Surface& surf, const ChunkRays& r, size_t m,
                                               ChunkPoints& s) {
    curvedHits<kSphere>(c, surf, r, m, s);
}

/// dst[i] = hit[i] ? T(src[i]) : miss.
template <typename T>
void storeOr(T* dst, const double* src, const uint8_t* hit, size_t m, T miss) {
    for (size_t i = 0; i < m; ++i) dst[i] = hit[i] ? T(src[i]) : miss;
}
/// dst[i] = hit[i] ? value : miss.
inline void storeConstOr(float* dst, float value, const uint8_t* hit, size_t m, float miss) {
    for (size_t i = 0; i < m; ++i) dst[i] = hit[i] ? value : miss;
}
/// Entries o to o + m of a vector array set to (x, y, z).
inline void fill3(Vec3Array<float>& dst, size_t o, size_t m, float x, float y, float z) {
    std::fill_n(dst.x.data() + o, m, x);
    std::fill_n(dst.y.data() + o, m, y);
    std::fill_n(dst.z.data() + o, m, z);
}

#include "geometry/camera_outline.inc"

/// One chunk of camera samples: the rays' image-plane coordinates, the hits,
/// then the hit's derivatives and the least squares (into local arrays, which
/// nothing else can alias, so the loop vectorises), then the stores, the
/// misses getting the background's geometry. kPlane: the plane z = 0, whose
/// Surface::at is (u, v, 0) with constant partials and normal.
template <bool kPlane>
size_t cameraChunk(const CameraFrame& c, const Surface& surf, const double* rx, const double* ry,
                   const uint32_t* pixel, size_t m, double footprint, SampleBatch& b, size_t o, float* coverage) {
    ChunkRays r;
    auto rays = [&](const double* x, const double* y) {
        for (size_t i = 0; i < m; ++i) {
            r.sx0[i] = (2 * x[i] / c.W - 1) * c.kx;
            r.sy0[i] = (1 - 2 * y[i] / c.H) * c.ky;
        }
    };
    rays(rx, ry);
    // The direction's change over a step of `footprint` pixels right and down:
    // dsx/dx = 2·kx/W, dsy/dy = −2·ky/H.
    const double gx = 2 * footprint / c.W * c.kx, gy = -2 * footprint / c.H * c.ky;
    const double sax = c.rx * gx, say = c.ry * gx, saz = c.rz * gx;
    const double sbx = c.ux * gy, sby = c.uy * gy, sbz = c.uz * gy;
    ChunkPoints s;
    size_t across = 0;
    if (kPlane) {
        // Surface::intersect's plane case; h = −ez·dz > 0 where the ray meets
        // the plane in front of the eye (planeCoverage).
        double h[kChunk];
        auto planeHits = [&] {
            for (size_t i = 0; i < m; ++i) {
                double dx, dy, dz;
                direction(c, r.sx0[i], r.sy0[i], dx, dy, dz);
                const double t = -c.ez / dz;
                const double px = c.ex + dx * t, py = c.ey + dy * t, pz = c.ez + dz * t;
                s.hit[i] = dz != 0 && t > 0 && finiteD(t) && finiteD(px) && finiteD(py) && finiteD(pz);
                s.px[i] = px;  // (u, v) = (x, y): the stores copy them
                s.py[i] = py;
                s.pz[i] = 0;
                h[i] = -c.ez * dz;
            }
        };
        planeHits();
        bool moved = false;
        double movedX[kChunk], movedY[kChunk];
        if (coverage && !surf.hardOutline)
            across = planeCoverage(c, rx, ry, h, m, footprint, movedX, movedY, coverage, moved);
        else if (coverage)
            for (size_t i = 0; i < m; ++i) coverage[i] = s.hit[i] ? 1.0f : 0.0f;
        if (moved) {  // rare: the chunks the horizon crosses, again with the moved samples
            rays(movedX, movedY);
            planeHits();
        }
    } else {
        const bool sphere = surf.shape == Shape::Sphere;
        sphere ? curvedHits<true>(c, surf, r, m, s) : curvedHits<false>(c, surf, r, m, s);
        if (coverage && !surf.hardOutline) {
            bool moved = false;
            double movedX[kChunk], movedY[kChunk];
            across = sphere ? curvedCoverage<true>(c, surf, rx, ry, r, s.hit, m, footprint, movedX, movedY, coverage, moved)
                            : curvedCoverage<false>(c, surf, rx, ry, r, s.hit, m, footprint, movedX, movedY, coverage, moved);
            if (moved) {  // the samples moved onto the covered part, hit again (the others keep their bits)
                ChunkRays mr;
                ChunkPoints ms;
                size_t at[kChunk], k = 0;
                for (size_t i = 0; i < m; ++i) {
                    if (movedX[i] == rx[i] && movedY[i] == ry[i]) continue;
                    r.sx0[i] = (2 * movedX[i] / c.W - 1) * c.kx;
                    r.sy0[i] = (1 - 2 * movedY[i] / c.H) * c.ky;
                    mr.sx0[k] = r.sx0[i], mr.sy0[k] = r.sy0[i];
                    at[k++] = i;
                }
                sphere ? curvedHitsApart<true>(c, surf, mr, k, ms) : curvedHitsApart<false>(c, surf, mr, k, ms);
                for (size_t j = 0; j < k; ++j) copyPoint(ms, j, s, at[j]);
            }
        } else if (coverage) {
            for (size_t i = 0; i < m; ++i) coverage[i] = s.hit[i] ? 1.0f : 0.0f;
        }
    }
    double ax[kChunk], ay[kChunk], az[kChunk], bx[kChunk], by[kChunk], bz[kChunk];
    double dudx[kChunk], dvdx[kChunk], dudy[kChunk], dvdy[kChunk];
    for (size_t i = 0; i < m; ++i) {
        // The plane's n = (0, 0, 1), dpdu = (1, 0, 0), dpdv = (0, 1, 0) as
        // constants: the compiler folds what IEEE arithmetic allows (1·x, x/1)
        // and keeps the rest (0·x is −0, NaN or 0).
        const double nx = kPlane ? 0.0 : s.nx[i], ny = kPlane ? 0.0 : s.ny[i], nz = kPlane ? 1.0 : s.nz[i];
        const double pux = kPlane ? 1.0 : s.pux[i], puy = kPlane ? 0.0 : s.puy[i], puz = kPlane ? 0.0 : s.puz[i];
        const double pvx = kPlane ? 0.0 : s.pvx[i], pvy = kPlane ? 1.0 : s.pvy[i], pvz = kPlane ? 0.0 : s.pvz[i];
        double dx, dy, dz;
        direction(c, r.sx0[i], r.sy0[i], dx, dy, dz);
        const double inv = 1 / (nx * dx + ny * dy + nz * dz);
        const double t = (nx * (s.px[i] - c.ex) + ny * (s.py[i] - c.ey) + nz * (s.pz[i] - c.ez)) * inv;
        double x0, x1, x2, y0, y1, y2;
        tangentStep(t, inv, nx, ny, nz, dx, dy, dz, sax, say, saz, x0, x1, x2);
        tangentStep(t, inv, nx, ny, nz, dx, dy, dz, sbx, sby, sbz, y0, y1, y2);
        leastSquares(pux, puy, puz, pvx, pvy, pvz, x0, x1, x2, dudx[i], dvdx[i]);
        leastSquares(pux, puy, puz, pvx, pvy, pvz, y0, y1, y2, dudy[i], dvdy[i]);
        // Keep dp consistent with the clamp applied to du/dv.
        ax[i] = clampLimit(x0), ay[i] = clampLimit(x1), az[i] = clampLimit(x2);
        bx[i] = clampLimit(y0), by[i] = clampLimit(y1), bz[i] = clampLimit(y2);
    }
    const uint8_t* hit = s.hit;
    std::copy_n(pixel, m, b.pixel.data() + o);
    std::copy_n(s.hit, m, b.hit.data() + o);
    storeOr(b.p.x.data() + o, s.px, hit, m, 0.0);
    storeOr(b.p.y.data() + o, s.py, hit, m, 0.0);
    if (kPlane) {  // u, v are the hit's x, y; z is 0 hit or miss
        std::copy_n(b.p.x.data() + o, m, b.u.data() + o);
        std::copy_n(b.p.y.data() + o, m, b.v.data() + o);
        std::fill_n(b.p.z.data() + o, m, 0.0);
    } else {
        storeOr(b.p.z.data() + o, s.pz, hit, m, 0.0);
        storeOr(b.u.data() + o, s.u, hit, m, 0.0);
        storeOr(b.v.data() + o, s.v, hit, m, 0.0);
    }
    auto store3 = [&](Vec3Array<float>& dst, const double* x, const double* y, const double* z, float missZ) {
        storeOr(dst.x.data() + o, x, hit, m, 0.0f);
        storeOr(dst.y.data() + o, y, hit, m, 0.0f);
        storeOr(dst.z.data() + o, z, hit, m, missZ);
    };
    auto const3 = [&](Vec3Array<float>& dst, float x, float y, float z, float missZ) {
        storeConstOr(dst.x.data() + o, x, hit, m, 0.0f);
        storeConstOr(dst.y.data() + o, y, hit, m, 0.0f);
        storeConstOr(dst.z.data() + o, z, hit, m, missZ);
    };
    if (kPlane) {
        // What const3 would store: the normal (0, 0, 1) and zero normal
        // derivatives hit or miss, so plain fills; the partials differ.
        fill3(b.nrm, o, m, 0, 0, 1);
        const3(b.dpdu, 1, 0, 0, 0);
        const3(b.dpdv, 0, 1, 0, 0);
        fill3(b.dndu, o, m, 0, 0, 0);
        fill3(b.dndv, o, m, 0, 0, 0);
    } else {
        store3(b.nrm, s.nx, s.ny, s.nz, 1.0f);
        store3(b.dpdu, s.pux, s.puy, s.puz, 0.0f);
        store3(b.dpdv, s.pvx, s.pvy, s.pvz, 0.0f);
        store3(b.dndu, s.nux, s.nuy, s.nuz, 0.0f);
        store3(b.dndv, s.nvx, s.nvy, s.nvz, 0.0f);
    }
    store3(b.dpdx, ax, ay, az, 0.0f);
    store3(b.dpdy, bx, by, bz, 0.0f);
    storeOr(b.dudx.data() + o, dudx, hit, m, 0.0f);
    storeOr(b.dudy.data() + o, dudy, hit, m, 0.0f);
    storeOr(b.dvdx.data() + o, dvdx, hit, m, 0.0f);
    storeOr(b.dvdy.data() + o, dvdy, hit, m, 0.0f);
    return across;
}

size_t run(const CameraFrame& c, const Surface& s, const double* rx, const double* ry, const uint32_t* pixel,
           size_t n, double footprint, SampleBatch& b, float* coverage) {
    size_t across = 0;
    for (size_t i0 = 0; i0 < n; i0 += kChunk) {
        const size_t m = std::min(kChunk, n - i0);
        float* cov = coverage ? coverage + i0 : nullptr;
        if (s.shape == Shape::Plane)
            across += cameraChunk<true>(c, s, rx + i0, ry + i0, pixel + i0, m, footprint, b, i0, cov);
        else
            across += cameraChunk<false>(c, s, rx + i0, ry + i0, pixel + i0, m, footprint, b, i0, cov);
    }
    return across;
}

/// The bake grid on the plane z = 0 (no camera): Surface::at(u, v) =
/// (u, v, 0) with its constant partials, u = rx/W and v = 1 − ry/H.
void grid(const double* rx, const double* ry, const uint32_t* pixel, size_t n, double footprint, double W, double H,
          SampleBatch& b, unsigned fields) {
    const double du = footprint / W, dv = -footprint / H;
    const float dudx = float(du), dvdy = float(dv), zx = float(0.0 * du), zy = float(0.0 * dv);  // −0 as dpdv·dvdy gives
    const bool wantP = fields & kFieldP, wantUV = fields & kFieldUV;
    for (size_t o = 0; o < n; o += kChunk) {
        const size_t m = std::min(kChunk, n - o);
        double u[kChunk], v[kChunk];
        for (size_t i = 0; i < m; ++i) {
            u[i] = rx[o + i] / W;
            v[i] = 1 - ry[o + i] / H;
        }
        std::copy_n(pixel + o, m, b.pixel.data() + o);
        std::fill_n(b.hit.data() + o, m, uint8_t(1));
        if (wantP) {
            std::copy_n(u, m, b.p.x.data() + o);
            std::copy_n(v, m, b.p.y.data() + o);
            std::fill_n(b.p.z.data() + o, m, 0.0);
        }
        if (wantUV) {
            std::copy_n(u, m, b.u.data() + o);
            std::copy_n(v, m, b.v.data() + o);
        }
    }
    // The rest are constants: written only where read (a noise bake reads p
    // and its differentials only; these stores were most of its geometry).
    if (fields & kFieldNormal) fill3(b.nrm, 0, n, 0, 0, 1);
    if (fields & kFieldDpduv) {
        fill3(b.dpdu, 0, n, 1, 0, 0);
        fill3(b.dpdv, 0, n, 0, 1, 0);
    }
    if (fields & kFieldDnduv) {
        fill3(b.dndu, 0, n, 0, 0, 0);
        fill3(b.dndv, 0, n, 0, 0, 0);
    }
    if (fields & kFieldDpdxy) {
        fill3(b.dpdx, 0, n, dudx, zx, zx);
        fill3(b.dpdy, 0, n, zy, dvdy, zy);
    }
    if (fields & kFieldDuvdxy) {
        std::fill_n(b.dudx.data(), n, dudx);
        std::fill_n(b.dudy.data(), n, 0.0f);
        std::fill_n(b.dvdx.data(), n, 0.0f);
        std::fill_n(b.dvdy.data(), n, dvdy);
    }
}

}  // namespace

extern const CameraKernels kCameraKernels{TEXBAKE_KERNEL_ISA, run, grid};

}  // namespace TEXBAKE_KERNEL_NS
}  // namespace texbake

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

/// The plane's horizon across each sample's footprint square. The ray from
/// raster (x, y) meets the plane z = 0 in front of the eye where h = −ez·dz
/// > 0 (t = −ez/dz > 0), and dz = fz + rz·sx + uz·sy is affine in (x, y): the
/// square's covered share is a half-plane's, halfPlaneCoverage of h at the
/// centre over the widths of h's changes along the square's two sides. A
/// sample whose centre misses but whose square does not moves along h's
/// gradient to h = half the square's largest h, onto the plane (its texture
/// there, as far away as the horizon, is what the covered part holds); the
/// others keep their positions and so their bits. Returns how many samples'
/// squares the horizon crosses; x, y are filled only when some do.
size_t planeCoverage(const CameraFrame& c, const double* rx, const double* ry, const double* h, size_t m,
                     double footprint, double* x, double* y, float* coverage, bool& moved) {
    // h = −ez·(fz + rz·sx + uz·sy) with sx = (2x/W − 1)·kx, sy = (1 − 2y/H)·ky:
    // its changes along the square's sides.
    const double ax = -c.ez * c.rz * (2 * c.kx / c.W), ay = -c.ez * c.uz * (-2 * c.ky / c.H);
    const double p = std::abs(ax * footprint), q = std::abs(ay * footprint), reach = 0.5 * (p + q);
    size_t across = 0;
    for (size_t i = 0; i < m; ++i) {
        coverage[i] = h[i] >= reach ? 1.0f : 0.0f;  // wholly on one side (0 also where h is not finite)
        across += h[i] < reach && h[i] > -reach;
    }
    moved = false;
    if (!across) return 0;
    const double g2 = ax * ax + ay * ay;
    for (size_t i = 0; i < m; ++i) {
        x[i] = rx[i];
        y[i] = ry[i];
        if (!(h[i] < reach && h[i] > -reach)) continue;
        // Shares within 1e-6 of 0 or 1 are taken as such: a pixel the horizon
        // only grazes keeps its sample as it is.
        const double share = halfPlaneCoverage(h[i], p, q);
        coverage[i] = share < 1e-6 ? 0.0f : (share > 1 - 1e-6 ? 1.0f : float(share));
        if (h[i] <= 0 && g2 > 0 && coverage[i] > 0) {
            const double lambda = (0.5 * (h[i] + reach) - h[i]) / g2;
            x[i] = rx[i] + lambda * ax;
            y[i] = ry[i] + lambda * ay;
            moved = true;
        }
    }
    return across;
}

/// Sub-rays per axis over an outline pixel's square (kOutlineGrid² in all):
/// the share within 1/8 (docs/performance.md has the measured choice of 8).
constexpr int kOutlineGrid = 8;

/// A quadratic function of the raster offset (δx, δy) from a pixel's centre:
/// its value, gradient and (constant) second derivatives there.
struct Quadratic {
    double q, qx, qy, qxx, qxy, qyy;
    /// Its largest change over the square |δx|, |δy| ≤ h, exactly bounded
    /// (the Taylor expansion of a quadratic ends at its second term): the
    /// linear part and the curved part apart.
    double slope(double h) const { return (std::abs(qx) + std::abs(qy)) * h; }
    double curve(double h) const { return 0.5 * (std::abs(qxx) + 2 * std::abs(qxy) + std::abs(qyy)) * h * h; }
    /// Whether its zero set may cross the square (a relative margin for the
    /// rounding of q itself).
    bool mayCross(double h, double scale) const { return std::abs(q) <= (slope(h) + curve(h)) * (1 + 1e-9) + 1e-12 * scale; }
};

/// |A + B·δx + C·δy|² − k·(a + b·δx + c·δy)² for 3-vectors A, B, C (the
/// third components zero for 2D), as a Quadratic.
inline Quadratic squaredMinus(const double* A, const double* B, const double* C, double k, double a, double b, double c) {
    auto dot = [](const double* u, const double* v) { return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]; };
    return {dot(A, A) - k * a * a,          2 * dot(A, B) - 2 * k * a * b, 2 * dot(A, C) - 2 * k * a * c,
            2 * dot(B, B) - 2 * k * b * b,  2 * dot(B, C) - 2 * k * b * c, 2 * dot(C, C) - 2 * k * c * c};
}

/// The sphere's or the cylinder's outline across each sample's footprint
/// square. The outline lies on conics of the image, each the zero set of a
/// quadratic function of the raster position: the sphere's silhouette and
/// the cylinder's sides where the discriminant D of the ray's quadratic is 0
/// (D = b² − 4·a·c, b and a built from the direction, affine in the raster
/// position), the cylinder's end circles where |e_xy·d_z + d_xy·(z_end − e_z)|²
/// = r²·d_z² (the ray meets the end's plane on the circle). A square that no
/// conic may cross (Quadratic::mayCross, an exact bound) is as point-sampled:
/// no extra ray, its bits as before. One the silhouette or a side alone
/// crosses, nearly straight over it (the curved part of D under 2% of its
/// linear part) and on the side its centre says, is a half-plane across the
/// square: halfPlaneCoverage of D over D's changes along the square's sides
/// (core/coverage.h), as the plane's horizon. The others (the ends, corners,
/// high curvature, a sphere under a few pixels) are shot with kOutlineGrid²
/// stratified sub-rays, each met with the surface as curvedHits meets it
/// (curvedRoot): the share is their hit fraction, within 1/kOutlineGrid of
/// the exact one. A sample whose centre misses but whose square does not
/// moves onto the covered part: half-way (in D) to the square's farthest
/// covered corner for a half-plane, else to the hitting sub-ray nearest its
/// centre; its texture there is what the covered part holds. Returns how
/// many squares the outline crosses; x, y are filled only when some do.
template <bool kSphere>
size_t curvedCoverage(const CameraFrame& c, const Surface& surf, const double* rx, const double* ry,
                      const ChunkRays& rays, const uint8_t* hit, size_t m, double footprint, double* x, double* y,
                      float* coverage, bool& moved) {
    const double rad = surf.radius, zlo = std::min(surf.zmin, surf.zmax), zhi = std::max(surf.zmin, surf.zmax);
    const double h = 0.5 * footprint;
    // The direction d = f + r·sx + u·sy changes by dX per pixel right and dY per pixel down.
    const double gx = 2 * c.kx / c.W, gy = -2 * c.ky / c.H;
    const double dX[3] = {c.rx * gx, c.ry * gx, c.rz * gx}, dY[3] = {c.ux * gy, c.uy * gy, c.uz * gy};
    // D/4 = (e·d)² − |d|²·cq, with the 2D vectors for the cylinder's side:
    // its second derivatives are the frame's constants, its value and slope
    // per sample (so the loop below is plain arithmetic that vectorises).
    const double e3[3] = {c.ex, c.ey, kSphere ? c.ez : 0.0};
    const double X3[3] = {dX[0], dX[1], kSphere ? dX[2] : 0.0}, Y3[3] = {dY[0], dY[1], kSphere ? dY[2] : 0.0};
    const double cq = e3[0] * e3[0] + e3[1] * e3[1] + e3[2] * e3[2] - rad * rad;
    const double eX = e3[0] * X3[0] + e3[1] * X3[1] + e3[2] * X3[2], eY = e3[0] * Y3[0] + e3[1] * Y3[1] + e3[2] * Y3[2];
    const double XX = X3[0] * X3[0] + X3[1] * X3[1] + X3[2] * X3[2], YY = Y3[0] * Y3[0] + Y3[1] * Y3[1] + Y3[2] * Y3[2];
    const double XY = X3[0] * Y3[0] + X3[1] * Y3[1] + X3[2] * Y3[2];
    const double dCurve =
        Quadratic{0, 0, 0, 2 * eX * eX - 2 * XX * cq, 2 * eX * eY - 2 * XY * cq, 2 * eY * eY - 2 * YY * cq}.curve(h);
    // The end circles: P = e_xy·d_z + d_xy·k (k = z_end − e_z) and d_z are
    // affine; E = |P|² − r²·d_z², whose second derivatives are constants.
    double endK[2] = {zlo - c.ez, zhi - c.ez}, endCurve[2], endB[2][2], endC[2][2];
    for (int e = 0; e < 2; ++e) {
        const double k = endK[e];
        const double B[3] = {c.ex * dX[2] + dX[0] * k, c.ey * dX[2] + dX[1] * k, 0};
        const double C[3] = {c.ex * dY[2] + dY[0] * k, c.ey * dY[2] + dY[1] * k, 0};
        const double A0[3] = {0, 0, 0};
        endCurve[e] = squaredMinus(A0, B, C, rad * rad, 0, dX[2], dY[2]).curve(h);
        endB[e][0] = B[0], endB[e][1] = B[1], endC[e][0] = C[0], endC[e][1] = C[1];
    }
    const double r2 = rad * rad;
    // The conics' second derivatives (constants of the frame), for the
    // groups' bounds below: D's, and each end circle's E.
    const double dxx = 2 * eX * eX - 2 * XX * cq, dxy = 2 * eX * eY - 2 * XY * cq, dyy = 2 * eY * eY - 2 * YY * cq;
    double exx[2], exy[2], eyy[2];
    for (int e = 0; e < 2; ++e) {
        const double* B = endB[e];
        const double* C = endC[e];
        exx[e] = 2 * (B[0] * B[0] + B[1] * B[1]) - 2 * r2 * dX[2] * dX[2];
        exy[e] = 2 * (B[0] * C[0] + B[1] * C[1]) - 2 * r2 * dX[2] * dY[2];
        eyy[e] = 2 * (C[0] * C[0] + C[1] * C[1]) - 2 * r2 * dY[2] * dY[2];
    }
    const double nX = std::sqrt(XX), nY = std::sqrt(YY);
    const double nB[2] = {std::sqrt(endB[0][0] * endB[0][0] + endB[0][1] * endB[0][1]),
                          std::sqrt(endB[1][0] * endB[1][0] + endB[1][1] * endB[1][1])};
    const double nC[2] = {std::sqrt(endC[0][0] * endC[0][0] + endC[0][1] * endC[0][1]),
                          std::sqrt(endC[1][0] * endC[1][0] + endC[1][1] * endC[1][1])};
    // Whether each conic may cross the bounding box of the squares of
    // samples i0 to i1: the same exact bound of a quadratic over a rectangle,
    // from the box's centre with half-widths wx, wy. A conic it rules out is
    // ruled out for each square inside (|q(p)| − bound_p ≥ |q(c)| − bound_box
    // for every square about p within the box, as the Taylor expansion
    // shows), so the per-sample test below would say the same of every such
    // sample: the margins (the relative 1e-6, and 1e-9 of an upper bound of
    // the terms' size over the box) keep that true in rounded arithmetic.
    auto boxMayCross = [&](size_t i0, size_t i1, bool& side, bool& end0, bool& end1) {
        double x0 = rx[i0], x1 = rx[i0], y0 = ry[i0], y1 = ry[i0];
        for (size_t i = i0 + 1; i < i1; ++i) {
            x0 = std::min(x0, rx[i]), x1 = std::max(x1, rx[i]);
            y0 = std::min(y0, ry[i]), y1 = std::max(y1, ry[i]);
        }
        const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
        const double wx = 0.5 * (x1 - x0) + h, wy = 0.5 * (y1 - y0) + h;
        auto curveOver = [wx, wy](double qxx, double qxy, double qyy) {
            return 0.5 * (std::abs(qxx) * wx * wx + 2 * std::abs(qxy) * wx * wy + std::abs(qyy) * wy * wy);
        };
        double d0, d1, d2;
        direction(c, (2 * cx / c.W - 1) * c.kx, (1 - 2 * cy / c.H) * c.ky, d0, d1, d2);
        const double dz = kSphere ? d2 : 0.0;
        const double ed = e3[0] * d0 + e3[1] * d1 + e3[2] * dz, dd = d0 * d0 + d1 * d1 + dz * dz;
        const double dXd = d0 * X3[0] + d1 * X3[1] + dz * X3[2], dYd = d0 * Y3[0] + d1 * Y3[1] + dz * Y3[2];
        const double q = ed * ed - dd * cq;
        const double bound = std::abs(2 * ed * eX - 2 * dXd * cq) * wx + std::abs(2 * ed * eY - 2 * dYd * cq) * wy +
                             curveOver(dxx, dxy, dyy);
        const double edMax = std::abs(ed) + std::abs(eX) * wx + std::abs(eY) * wy;
        const double dMax = std::sqrt(dd) + nX * wx + nY * wy;
        side = side && !(std::abs(q) > bound * (1 + 1e-6) + 1e-9 * (edMax * edMax + dMax * dMax * std::abs(cq)));
        for (int e = 0; e < 2 && !kSphere; ++e) {
            bool& end = e == 0 ? end0 : end1;
            if (!end) continue;
            const double k = endK[e];
            const double A0 = c.ex * d2 + d0 * k, A1 = c.ey * d2 + d1 * k;
            const double E = A0 * A0 + A1 * A1 - r2 * d2 * d2;
            const double Ex = 2 * (A0 * endB[e][0] + A1 * endB[e][1]) - 2 * r2 * d2 * dX[2];
            const double Ey = 2 * (A0 * endC[e][0] + A1 * endC[e][1]) - 2 * r2 * d2 * dY[2];
            const double eb = std::abs(Ex) * wx + std::abs(Ey) * wy + curveOver(exx[e], exy[e], eyy[e]);
            const double aMax = std::sqrt(A0 * A0 + A1 * A1) + nB[e] * wx + nC[e] * wy;
            const double zMax = std::abs(d2) + std::abs(dX[2]) * wx + std::abs(dY[2]) * wy;
            end = !(std::abs(E) > eb * (1 + 1e-6) + 1e-9 * (aMax * aMax + r2 * zMax * zMax));
        }
    };
    // The whole chunk first, then each group of kGroup samples, for the
    // conics the chunk did not rule out: most chunks and groups are far from
    // the outline and skip the per-sample test; the coverage is the same,
    // bit for bit.
    bool chunkSide = true, chunkEnd0 = !kSphere, chunkEnd1 = !kSphere;
    boxMayCross(0, m, chunkSide, chunkEnd0, chunkEnd1);
    moved = false;
    if (!chunkSide && !chunkEnd0 && !chunkEnd1) {
        for (size_t i = 0; i < m; ++i) coverage[i] = hit[i] ? 1.0f : 0.0f;
        return 0;
    }
    constexpr size_t kGroup = 8;
    // How an outline sample's share is found (straight[i]).
    enum : uint8_t { kGrid, kHalfPlane, kMissed, kEnd0, kEnd1 };
    uint8_t near[kChunk], straight[kChunk];
    size_t anyNear = 0;
    for (size_t i0 = 0; i0 < m; i0 += kGroup) {
        const size_t i1 = std::min(m, i0 + kGroup);
        bool ts = chunkSide, t0 = chunkEnd0, t1 = chunkEnd1;
        boxMayCross(i0, i1, ts, t0, t1);
        if (!ts && !t0 && !t1) {
            for (size_t i = i0; i < i1; ++i) near[i] = 0, straight[i] = kGrid;
            continue;
        }
        for (size_t i = i0; i < i1; ++i) {
            double d0, d1, d2;
            direction(c, rays.sx0[i], rays.sy0[i], d0, d1, d2);
            const double dz = kSphere ? d2 : 0.0;
            const double ed = e3[0] * d0 + e3[1] * d1 + e3[2] * dz, dd = d0 * d0 + d1 * d1 + dz * dz;
            const double dXd = d0 * X3[0] + d1 * X3[1] + dz * X3[2], dYd = d0 * Y3[0] + d1 * Y3[1] + dz * Y3[2];
            const double q = ed * ed - dd * cq;
            const double slope = (std::abs(2 * ed * eX - 2 * dXd * cq) + std::abs(2 * ed * eY - 2 * dYd * cq)) * h;
            const bool side =
                ts && std::abs(q) <= (slope + dCurve) * (1 + 1e-9) + 1e-12 * (ed * ed + std::abs(dd * cq));
            bool ends = false;
            int endNear[2] = {0, 0}, endFlat[2] = {0, 0};
            for (int e = 0; e < 2 && !kSphere; ++e) {
                const double k = endK[e];
                const double A0 = c.ex * d2 + d0 * k, A1 = c.ey * d2 + d1 * k;
                const double E = A0 * A0 + A1 * A1 - r2 * d2 * d2;
                const double Ex = 2 * (A0 * endB[e][0] + A1 * endB[e][1]) - 2 * r2 * d2 * dX[2];
                const double Ey = 2 * (A0 * endC[e][0] + A1 * endC[e][1]) - 2 * r2 * d2 * dY[2];
                const double endSlope = (std::abs(Ex) + std::abs(Ey)) * h;
                endNear[e] = (e == 0 ? t0 : t1) && std::abs(E) <= (endSlope + endCurve[e]) * (1 + 1e-9) +
                                                                  1e-12 * (A0 * A0 + A1 * A1 + r2 * d2 * d2);
                endFlat[e] = endCurve[e] <= 0.02 * endSlope;
                ends |= bool(endNear[e]);
            }
            near[i] = side || ends;
            // One end's circle alone, nearly straight: its half-plane
            // (kEnd0, kEnd1), whichever side the centre is on.
            const bool end0 = !side && endNear[0] && !endNear[1] && endFlat[0];
            const bool end1 = !side && endNear[1] && !endNear[0] && endFlat[1];
            // The silhouette or a side alone, nearly straight: a half-plane
            // (kHalfPlane) where the centre's status is its side's; where the
            // centre misses on the D ≥ 0 side (a ray past the cylinder's end,
            // or one meeting the sphere behind the eye) both sides miss, as
            // the status changes only across the conics (kMissed).
            const bool single = side && !ends && dCurve <= 0.02 * slope;
            straight[i] = end0   ? kEnd0
                          : end1   ? kEnd1
                          : !single ? kGrid
                          : bool(hit[i]) == (q >= 0) ? kHalfPlane
                          : !hit[i]  ? kMissed
                                     : kGrid;
            anyNear += near[i];
        }
    }
    for (size_t i = 0; i < m; ++i) coverage[i] = hit[i] ? 1.0f : 0.0f;
    if (!anyNear) return 0;
    size_t across = 0;
    for (size_t i = 0; i < m; ++i) {
        x[i] = rx[i];
        y[i] = ry[i];
        if (!near[i] || straight[i] == kMissed) continue;
        if (straight[i] == kHalfPlane) {
            double d0, d1, d2;
            direction(c, rays.sx0[i], rays.sy0[i], d0, d1, d2);
            const double dz = kSphere ? d2 : 0.0;
            const double ed = e3[0] * d0 + e3[1] * d1 + e3[2] * dz, dd = d0 * d0 + d1 * d1 + dz * dz;
            const double dXd = d0 * X3[0] + d1 * X3[1] + dz * X3[2], dYd = d0 * Y3[0] + d1 * Y3[1] + dz * Y3[2];
            const Quadratic D{ed * ed - dd * cq, 2 * ed * eX - 2 * dXd * cq, 2 * ed * eY - 2 * dYd * cq, 0, 0, 0};
            const double p = std::abs(D.qx) * footprint, q = std::abs(D.qy) * footprint, reach = 0.5 * (p + q);
            const double share = halfPlaneCoverage(D.q, p, q);
            const float cov = share < 1e-6 ? 0.0f : (share > 1 - 1e-6 ? 1.0f : float(share));
            if (cov == 0 || cov == 1) continue;  // wholly on one side: as point-sampled
            bool ok = true;
            double mx = rx[i], my = ry[i];
            if (!hit[i]) {  // onto the covered side, half-way in D to the farthest covered corner
                const double g2 = D.qx * D.qx + D.qy * D.qy, lambda = (0.5 * (D.q + reach) - D.q) / g2;
                mx = rx[i] + lambda * D.qx;
                my = ry[i] + lambda * D.qy;
                double dx, dy, dz, t;
                ok = g2 > 0 && curvedRoot<kSphere>(c, rad, zlo, zhi, (2 * mx / c.W - 1) * c.kx,
                                                   (1 - 2 * my / c.H) * c.ky, dx, dy, dz, t);
            }
            if (ok) {
                ++across;
                coverage[i] = cov;
                if (!hit[i]) x[i] = mx, y[i] = my, moved = true;
                continue;
            }
            // The covered side's point misses too (past the cylinder's end):
            // both sides miss, as point-sampled.
            if (D.qx * D.qx + D.qy * D.qy > 0) continue;
        }
        if (!kSphere && (straight[i] == kEnd0 || straight[i] == kEnd1)) {
            // The hit status changes only across the conics, so on each side
            // of the one crossing this square it is constant: the centre's
            // on its side, and on the other side that of a point half-way
            // (in E) to the farthest corner there. Where they differ the
            // share is the hit side's; a centre that misses moves to that
            // point, which hits.
            const int e = straight[i] == kEnd0 ? 0 : 1;
            double d0, d1, d2;
            direction(c, rays.sx0[i], rays.sy0[i], d0, d1, d2);
            const double k = endK[e];
            const double A0 = c.ex * d2 + d0 * k, A1 = c.ey * d2 + d1 * k;
            const double E = A0 * A0 + A1 * A1 - r2 * d2 * d2;
            const double Ex = 2 * (A0 * endB[e][0] + A1 * endB[e][1]) - 2 * r2 * d2 * dX[2];
            const double Ey = 2 * (A0 * endC[e][0] + A1 * endC[e][1]) - 2 * r2 * d2 * dY[2];
            const double p = std::abs(Ex) * footprint, q = std::abs(Ey) * footprint, reach = 0.5 * (p + q);
            const double g2 = Ex * Ex + Ey * Ey;
            const double positive = halfPlaneCoverage(E, p, q);  // the share where E > 0
            if (!(g2 > 0) || positive < 1e-6 || positive > 1 - 1e-6) continue;  // as point-sampled
            const double farther = E > 0 ? E - reach : E + reach;  // the other side's farthest corner
            const double lambda = (0.5 * farther - E) / g2;
            const double mx = rx[i] + lambda * Ex, my = ry[i] + lambda * Ey;
            double dx, dy, dz, t;
            const bool other = curvedRoot<kSphere>(c, rad, zlo, zhi, (2 * mx / c.W - 1) * c.kx,
                                                   (1 - 2 * my / c.H) * c.ky, dx, dy, dz, t);
            if (other == bool(hit[i])) continue;  // the same on both sides: as point-sampled
            const double share = bool(hit[i]) == (E > 0) ? positive : 1 - positive;
            const float cov = share < 1e-6 ? 0.0f : (share > 1 - 1e-6 ? 1.0f : float(share));
            if (cov == 0 || cov == 1) continue;
            ++across;
            coverage[i] = cov;
            if (!hit[i]) x[i] = mx, y[i] = my, moved = true;
            continue;
        }
        // Every sub-ray's hit first, in a loop of plain arithmetic that
        // vectorises; then the count and the nearest hit.
        constexpr int all = kOutlineGrid * kOutlineGrid;
        uint8_t subHit[all];
        for (int s = 0; s < all; ++s) {
            const double px = rx[i] + ((s % kOutlineGrid + 0.5) / kOutlineGrid - 0.5) * footprint;
            const double py = ry[i] + ((s / kOutlineGrid + 0.5) / kOutlineGrid - 0.5) * footprint;
            double dx, dy, dz, t;
            subHit[s] = curvedRoot<kSphere>(c, rad, zlo, zhi, (2 * px / c.W - 1) * c.kx, (1 - 2 * py / c.H) * c.ky, dx,
                                            dy, dz, t);
        }
        int count = 0;
        double best = HUGE_VAL, bx = rx[i], by = ry[i];
        for (int s = 0; s < all; ++s) {
            if (!subHit[s]) continue;
            ++count;
            const double ox = ((s % kOutlineGrid + 0.5) / kOutlineGrid - 0.5) * footprint;
            const double oy = ((s / kOutlineGrid + 0.5) / kOutlineGrid - 0.5) * footprint;
            const double d2 = ox * ox + oy * oy;
            if (d2 < best) best = d2, bx = rx[i] + ox, by = ry[i] + oy;
        }
        if (count == 0 || count == all) continue;  // wholly on one side: as point-sampled
        ++across;
        coverage[i] = float(double(count) / all);
        if (!hit[i]) {
            x[i] = bx;
            y[i] = by;
            moved = true;
        }
    }
    return across;
}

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

// The mappings' loops (mappings/affine.h): the solid mapping's transform,
// and the spherical and cylindrical mappings whole. Included by
// affine_<isa>.cpp with TEXBAKE_KERNEL_NS and TEXBAKE_KERNEL_ISA defined
// (flags in CMakeLists.txt). Plain loops the compiler vectorises for the
// build's instruction set; the arithmetic is written out here rather than
// calling Transform's inline members, so no out-of-line copy built with
// this file's flags can stand in for the baseline's (finiteOr0 and trig.h
// have internal linkage).

#include <cfloat>
#include <cmath>

#include "core/finite.h"
#include "core/trig.h"
#include "mappings/affine.h"

namespace texbake {
namespace TEXBAKE_KERNEL_NS {
namespace {

void points(const double* m, const double* __restrict x, const double* __restrict y, const double* __restrict z,
            size_t n, double* __restrict qx, double* __restrict qy, double* __restrict qz) {
    const double m0 = m[0], m1 = m[1], m2 = m[2], m3 = m[3], m4 = m[4], m5 = m[5], m6 = m[6], m7 = m[7];
    const double m8 = m[8], m9 = m[9], m10 = m[10], m11 = m[11];
    for (size_t i = 0; i < n; ++i) {
        const double px = x[i], py = y[i], pz = z[i];
        qx[i] = m0 * px + m1 * py + m2 * pz + m3;
        qy[i] = m4 * px + m5 * py + m6 * pz + m7;
        qz[i] = m8 * px + m9 * py + m10 * pz + m11;
    }
}

void vectors(const double* m, const float* __restrict x, const float* __restrict y, const float* __restrict z,
             size_t n, float* __restrict ox, float* __restrict oy, float* __restrict oz) {
    const double m0 = m[0], m1 = m[1], m2 = m[2], m4 = m[4], m5 = m[5], m6 = m[6];
    const double m8 = m[8], m9 = m[9], m10 = m[10];
    for (size_t i = 0; i < n; ++i) {
        const double vx = x[i], vy = y[i], vz = z[i];
        ox[i] = finiteOr0(m0 * vx + m1 * vy + m2 * vz);
        oy[i] = finiteOr0(m4 * vx + m5 * vy + m6 * vz);
        oz[i] = finiteOr0(m8 * vx + m9 * vy + m10 * vz);
    }
}

constexpr double kPi = 3.14159265358979323846;
constexpr double kInvPi = 1 / kPi, kInv2Pi = 1 / (2 * kPi);

inline bool finiteD(double v) { return std::abs(v) <= DBL_MAX; }  // isfinite, written so loops vectorise

/// The mappings' clampPeriod: the angle derivative clamped to one period,
/// 1 where it is not finite.
inline float clampPeriod(double d) {
    const double c = d < -1.0 ? -1.0 : (1.0 < d ? 1.0 : d);
    return finiteD(d) ? float(c) : 1.0f;
}

/// One sample's point and differentials under the matrix, as Transform's
/// applyPoint / applyVector compute them (the same products and sums in the
/// same order), in double.
struct Transformed {
    double qx, qy, qz, ax, ay, az, bx, by, bz;
    bool diffsFinite;
};
inline Transformed transformSample(const double (&m)[12], double x, double y, double z, double ux, double uy,
                                   double uz, double vx, double vy, double vz) {
    Transformed r;
    r.qx = m[0] * x + m[1] * y + m[2] * z + m[3];
    r.qy = m[4] * x + m[5] * y + m[6] * z + m[7];
    r.qz = m[8] * x + m[9] * y + m[10] * z + m[11];
    r.ax = m[0] * ux + m[1] * uy + m[2] * uz;
    r.ay = m[4] * ux + m[5] * uy + m[6] * uz;
    r.az = m[8] * ux + m[9] * uy + m[10] * uz;
    r.bx = m[0] * vx + m[1] * vy + m[2] * vz;
    r.by = m[4] * vx + m[5] * vy + m[6] * vz;
    r.bz = m[8] * vx + m[9] * vy + m[10] * vz;
    r.diffsFinite = finiteD(r.ax) && finiteD(r.ay) && finiteD(r.az) && finiteD(r.bx) && finiteD(r.by) && finiteD(r.bz);
    return r;
}

void spherical(const double* m, const double* __restrict px, const double* __restrict py,
               const double* __restrict pz, const float* __restrict xx, const float* __restrict xy,
               const float* __restrict xz, const float* __restrict yx, const float* __restrict yy,
               const float* __restrict yz, size_t n, int latlong, float* __restrict s, float* __restrict t,
               float* __restrict dsdx, float* __restrict dsdy, float* __restrict dtdx, float* __restrict dtdy) {
    double mm[12];
    for (int k = 0; k < 12; ++k) mm[k] = m[k];
    for (size_t i = 0; i < n; ++i) {
        const Transformed f = transformSample(mm, px[i], py[i], pz[i], xx[i], xy[i], xz[i], yx[i], yy[i], yz[i]);
        const double qx = f.qx, qy = f.qy, qz = f.qz, ax = f.ax, ay = f.ay, az = f.az, bx = f.bx, by = f.by, bz = f.bz;
        const bool diffsFinite = f.diffsFinite;
        const double rho2 = qx * qx + qy * qy, r2 = rho2 + qz * qz, rho = std::sqrt(rho2);
        // Off the axis and finite; the rest (zeros, or the axis's dρ) is the
        // caller's, from the same formulas one sample at a time.
        const bool regular = r2 > 0 && finiteD(r2) && diffsFinite && rho > 0;
        const double theta = trig::atan2Fast(rho, qz);
        double phi = trig::atan2Fast(qy, qx);
        phi = phi < 0 ? phi + 2 * kPi : phi;
        // θ = atan2(ρ, z): dθ = (z dρ − ρ dz) / r², dρ = (x dx + y dy) / ρ.
        const float sTheta = float(theta * kInvPi), tPhi = float(phi * kInv2Pi);
        const float dThetaX = finiteOr0((qz * ((qx * ax + qy * ay) / rho) - rho * az) / r2 * kInvPi);
        const float dThetaY = finiteOr0((qz * ((qx * bx + qy * by) / rho) - rho * bz) / r2 * kInvPi);
        const float dPhiX = clampPeriod((qx * ay - qy * ax) / rho2 * kInv2Pi);
        const float dPhiY = clampPeriod((qx * by - qy * bx) / rho2 * kInv2Pi);
        // latlong: (s, t) = (φ/2π, 1 − θ/π).
        s[i] = regular ? (latlong ? tPhi : sTheta) : NAN;
        dsdx[i] = latlong ? dPhiX : dThetaX;
        dsdy[i] = latlong ? dPhiY : dThetaY;
        t[i] = latlong ? float(1 - double(sTheta)) : tPhi;
        dtdx[i] = latlong ? -dThetaX : dPhiX;
        dtdy[i] = latlong ? -dThetaY : dPhiY;
    }
}

void cylindrical(const double* m, const double* __restrict px, const double* __restrict py,
                 const double* __restrict pz, const float* __restrict xx, const float* __restrict xy,
                 const float* __restrict xz, const float* __restrict yx, const float* __restrict yy,
                 const float* __restrict yz, size_t n, float* __restrict s, float* __restrict t,
                 float* __restrict dsdx, float* __restrict dsdy, float* __restrict dtdx, float* __restrict dtdy) {
    double mm[12];
    for (int k = 0; k < 12; ++k) mm[k] = m[k];
    for (size_t i = 0; i < n; ++i) {
        const Transformed f = transformSample(mm, px[i], py[i], pz[i], xx[i], xy[i], xz[i], yx[i], yy[i], yz[i]);
        const double qx = f.qx, qy = f.qy, qz = f.qz, ax = f.ax, ay = f.ay, az = f.az, bx = f.bx, by = f.by, bz = f.bz;
        const bool diffsFinite = f.diffsFinite;
        const bool ok = finiteD(qx) && finiteD(qy) && finiteD(qz) && diffsFinite;
        const double rho2 = qx * qx + qy * qy;
        // d(atan2(y, x)) / 2π, continuous across the seam; on the axis
        // not finite, so one period.
        const double dAngleX = rho2 > 0 ? (qx * ay - qy * ax) / rho2 * kInv2Pi : HUGE_VAL;
        const double dAngleY = rho2 > 0 ? (qx * by - qy * bx) / rho2 * kInv2Pi : HUGE_VAL;
        s[i] = ok ? float((kPi + trig::atan2Fast(qy, qx)) * kInv2Pi) : 0.0f;
        t[i] = ok ? float(qz) : 0.0f;
        dsdx[i] = ok ? clampPeriod(dAngleX) : 0.0f;
        dsdy[i] = ok ? clampPeriod(dAngleY) : 0.0f;
        dtdx[i] = ok ? float(az) : 0.0f;
        dtdy[i] = ok ? float(bz) : 0.0f;
    }
}

}  // namespace

extern const AffineKernels kAffineKernels = {TEXBAKE_KERNEL_ISA, points, vectors, spherical, cylindrical};

}  // namespace TEXBAKE_KERNEL_NS
}  // namespace texbake

// The mappings' loops (mappings/mapping_kernels.h): the solid mapping's transform,
// and the spherical and cylindrical mappings whole. Built once per
// instruction set (texbake_isa_family in CMakeLists.txt; flags from
// cmake/texbakeIsa.cmake). Plain loops the compiler vectorises for the
// build's instruction set; the arithmetic is written out here rather than
// calling Transform's inline members, so no out-of-line copy built with
// this file's flags can stand in for the baseline's (finiteOr0 and trig.h
// have internal linkage).

#include <cmath>

#include "core/finite.h"
#include "core/trig.h"
#include "mappings/mapping_kernels.h"
#include "mappings/angles.h"

namespace texbake {
namespace TEXBAKE_KERNEL_NS {
namespace {

/// Row r of the matrix times (x, y, z): Transform::applyPoint / applyVector's
/// products and sums in their order (a point adds m[4r + 3] after).
inline double row(const double* m, int r, double x, double y, double z) {
    return m[4 * r] * x + m[4 * r + 1] * y + m[4 * r + 2] * z;
}

void points(const double* m, const double* __restrict x, const double* __restrict y, const double* __restrict z,
            size_t n, double* __restrict qx, double* __restrict qy, double* __restrict qz) {
    double mm[12];
    for (int k = 0; k < 12; ++k) mm[k] = m[k];
    for (size_t i = 0; i < n; ++i) {
        qx[i] = row(mm, 0, x[i], y[i], z[i]) + mm[3];
        qy[i] = row(mm, 1, x[i], y[i], z[i]) + mm[7];
        qz[i] = row(mm, 2, x[i], y[i], z[i]) + mm[11];
    }
}

void vectors(const double* m, const float* __restrict x, const float* __restrict y, const float* __restrict z,
             size_t n, float* __restrict ox, float* __restrict oy, float* __restrict oz) {
    double mm[12];
    for (int k = 0; k < 12; ++k) mm[k] = m[k];
    for (size_t i = 0; i < n; ++i) {
        const double vx = x[i], vy = y[i], vz = z[i];
        ox[i] = finiteOr0(row(mm, 0, vx, vy, vz));
        oy[i] = finiteOr0(row(mm, 1, vx, vy, vz));
        oz[i] = finiteOr0(row(mm, 2, vx, vy, vz));
    }
}

/// One sample's point and differentials under the matrix, in double.
struct Transformed {
    double qx, qy, qz, ax, ay, az, bx, by, bz;
    bool diffsFinite;
};
inline Transformed transformSample(const double* m, double x, double y, double z, double ux, double uy, double uz,
                                   double vx, double vy, double vz) {
    Transformed r;
    r.qx = row(m, 0, x, y, z) + m[3];
    r.qy = row(m, 1, x, y, z) + m[7];
    r.qz = row(m, 2, x, y, z) + m[11];
    r.ax = row(m, 0, ux, uy, uz);
    r.ay = row(m, 1, ux, uy, uz);
    r.az = row(m, 2, ux, uy, uz);
    r.bx = row(m, 0, vx, vy, vz);
    r.by = row(m, 1, vx, vy, vz);
    r.bz = row(m, 2, vx, vy, vz);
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
        const float dPhiX = clampPeriod(dAngle(qx, qy, rho2, ax, ay));
        const float dPhiY = clampPeriod(dAngle(qx, qy, rho2, bx, by));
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
        s[i] = ok ? float((kPi + trig::atan2Fast(qy, qx)) * kInv2Pi) : 0.0f;
        // Saturated where the double leaves float's range (a grazing pixel's
        // differentials under a huge scale), as the other mappings' are.
        t[i] = ok ? saturateToFloat(qz) : 0.0f;
        dsdx[i] = ok ? clampPeriod(dAngle(qx, qy, rho2, ax, ay)) : 0.0f;  // one period on the axis
        dsdy[i] = ok ? clampPeriod(dAngle(qx, qy, rho2, bx, by)) : 0.0f;
        dtdx[i] = ok ? saturateToFloat(az) : 0.0f;
        dtdy[i] = ok ? saturateToFloat(bz) : 0.0f;
    }
}

}  // namespace

extern const MappingKernels kMappingKernels = {TEXBAKE_KERNEL_ISA, points, vectors, spherical, cylindrical};

}  // namespace TEXBAKE_KERNEL_NS
}  // namespace texbake

// The solid mapping's transform loops (mappings/affine.h), included by
// affine_<isa>.cpp with TEXBAKE_KERNEL_NS and TEXBAKE_KERNEL_ISA defined
// (flags in CMakeLists.txt). Plain loops the compiler vectorises for the
// build's instruction set; the arithmetic is written out here rather than
// calling Transform's inline members, so no out-of-line copy built with
// this file's flags can stand in for the baseline's (finiteOr0 has internal
// linkage).

#include <cmath>

#include "core/finite.h"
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

}  // namespace

extern const AffineKernels kAffineKernels = {TEXBAKE_KERNEL_ISA, points, vectors};

}  // namespace TEXBAKE_KERNEL_NS
}  // namespace texbake

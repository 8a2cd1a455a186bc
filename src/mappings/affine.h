#pragma once
// The solid mapping's affine transform of a batch's points and differentials
// (mappings.cpp), built once per instruction set (src/mappings/affine.inc)
// and chosen with the noise kernels. The same products and sums in the same
// order as Transform::applyPoint/applyVector, so the same bits on every build.

#include <cstddef>

#include "core/isa_tables.h"

namespace texbake {

struct AffineKernels {
    const char* isa;
    /// q = m·(x, y, z, 1) for n points (m: the first 12 entries of a
    /// row-major 4×4 matrix).
    void (*points)(const double* m, const double* x, const double* y, const double* z, size_t n, double* qx,
                   double* qy, double* qz);
    /// o = m·(x, y, z, 0) for n vectors, each component rounded to float and
    /// 0 where that is not finite (finiteOr0).
    void (*vectors)(const double* m, const float* x, const float* y, const float* z, size_t n, float* ox,
                    float* oy, float* oz);
};

/// The kernels of the instruction set the noise kernels use.
const AffineKernels& affineKernels();
/// Kernels of one instruction set; null when this build or CPU lacks it.
const AffineKernels* affineKernelsFor(const char* isa);

TEXBAKE_PER_ISA_TABLES(AffineKernels, kAffineKernels)

}  // namespace texbake

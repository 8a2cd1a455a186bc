#pragma once
// The mappings' loops (mappings.cpp): the solid mapping's affine transform of
// a batch's points and differentials, and the spherical and cylindrical
// mappings whole: the "mapping" family, built once per instruction set
// (mapping_kernels.inc) and chosen by what it needs. The same products and sums in the same
// order as Transform::applyPoint/applyVector, the angles by core/trig.h's
// atan2, so the same bits on every build.

#include <cstddef>

#include "core/isa_family.h"

namespace texbake {

struct MappingKernels {
    const char* isa;
    /// q = m·(x, y, z, 1) for n points (m: the first 12 entries of a
    /// row-major 4×4 matrix).
    void (*points)(const double* m, const double* x, const double* y, const double* z, size_t n, double* qx,
                   double* qy, double* qz);
    /// o = m·(x, y, z, 0) for n vectors, each component rounded to float and
    /// 0 where that is not finite (finiteOr0).
    void (*vectors)(const double* m, const float* x, const float* y, const float* z, size_t n, float* ox,
                    float* oy, float* oz);
    /// The spherical mapping of n samples (points p, differentials dpdx as
    /// x*, dpdy as y*) under m: (s, t) and their derivatives, pbrt's layout
    /// or (latlong ≠ 0) latlong's. Where sample i is not finite or on the
    /// axis (ρ = 0) s[i] is NaN and the rest not meaningful: the caller
    /// computes those samples one at a time (s is finite everywhere else).
    void (*spherical)(const double* m, const double* px, const double* py, const double* pz, const float* xx,
                      const float* xy, const float* xz, const float* yx, const float* yy, const float* yz,
                      size_t n, int latlong, float* s, float* t, float* dsdx, float* dsdy, float* dtdx,
                      float* dtdy);
    /// The cylindrical mapping of n samples, every case (not finite: zeros).
    void (*cylindrical)(const double* m, const double* px, const double* py, const double* pz, const float* xx,
                        const float* xy, const float* xz, const float* yx, const float* yy, const float* yz,
                        size_t n, float* s, float* t, float* dsdx, float* dsdy, float* dtdx, float* dtdy);
};

/// The kernels of the best build the chosen level runs (core/isa.h).
const MappingKernels& mappingKernels();
/// Kernels of one instruction set; null when this build or CPU lacks it.
const MappingKernels* mappingKernelsFor(const char* isa);

TEXBAKE_PER_ISA_TABLES(MappingKernels, kMappingKernels)

}  // namespace texbake

#pragma once
// The vectorised hot loops, compiled once per instruction set (SSE2, AVX2,
// AVX-512) and picked at run time. Every variant performs the same IEEE
// operations in the same order (no FMA contraction, no fast-math; the one
// fused multiply-add in the AVX-512 gradient multiplies by 0 or ±1, which is
// exact), so all give the same bits; TEXBAKE_ISA=sse2|avx2|avx512 forces a
// lower one.

#include <cstddef>
#include <cstring>

#include "core/isa_tables.h"
#include "noise/fbm.h"
#include "noise/noise.h"

namespace texbake {

struct NoiseKernels {
    const char* isa;
    void (*noise)(const NoiseLattice&, const double* x, const double* y, const double* z, float* out, size_t n,
                  const NoisePeriod& period);
    /// pbrt's FBm or Turbulence (s.turbulence), every octave of a chunk of
    /// samples while it is in registers: out[i] = Σₖ weightₖ(count[i]) · ωᵏ ·
    /// noise(λₖ·p[i]) (|noise| for turbulence), λₖ = scale·lacunarityᵏ, the
    /// period doubling each octave; count[i] is the sample's (fractional)
    /// octave count, at most s.maxOctaves. s.clamp is the caller's business.
    /// With `affine` (12 doubles, the rows of a 3×4 matrix M) the points are
    /// M·(x, y, z, 1), computed a chunk at a time as Transform::applyPoint
    /// computes it (the same operations, so the same bits) instead of by the
    /// caller into arrays: a solid mapping fused into the kernel.
    void (*octaves)(const OctaveSettings& s, double scale, double lacunarity, const double* x, const double* y,
                    const double* z, const double* affine, const float* count, float* out, size_t n);
    /// noiseGradient at n points (gx[i], gy[i], gz[i]): the same bits.
    void (*gradient)(const NoiseLattice&, const double* x, const double* y, const double* z, size_t n,
                     const NoisePeriod& period, double* gx, double* gy, double* gz);
};

/// The kernels for the best instruction set this CPU has (or TEXBAKE_ISA).
const NoiseKernels& noiseKernels();

/// Kernels of one instruction set; null when this build or CPU lacks it.
const NoiseKernels* noiseKernelsFor(const char* isa);

/// The table of a family of per-instruction-set loops (the camera's, the
/// sub-sampling's) for `isa`, chosen like the noise kernels: null where this
/// build or CPU lacks it.
template <typename Kernels>
const Kernels* kernelsFor(const char* isa, const Kernels& sse2, const Kernels& avx2, const Kernels& avx512) {
    if (!noiseKernelsFor(isa)) return nullptr;  // not on this CPU
    if (!std::strcmp(isa, "sse2")) return &sse2;
    if (!std::strcmp(isa, "avx2")) return &avx2;
    if (!std::strcmp(isa, "avx512")) return &avx512;
    return nullptr;
}

/// A family's table for the instruction set the noise kernels use, looked
/// up once (forIsa: the family's kernelsFor wrapper).
template <typename Kernels>
const Kernels& chosenKernels(const Kernels* (*forIsa)(const char*)) {
    static const Kernels* k = forIsa(noiseKernels().isa);
    return *k;
}

TEXBAKE_PER_ISA_TABLES(NoiseKernels, kNoiseKernels)

}  // namespace texbake

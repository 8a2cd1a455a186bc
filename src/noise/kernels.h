#pragma once
// The noise kernels, a per-ISA family (core/isa_family.h): the generic loops
// of kernels.inc built for each instruction set, plus AVX-512 VBMI byte
// lookups (kernels_vbmi.inc). Every build performs the same IEEE operations
// in the same order (no FMA contraction, no fast-math; the one fused
// multiply-add in the AVX-512 gradient multiplies by 0 or ±1, which is
// exact), so all give the same bits.

#include <cstddef>

#include "core/isa_family.h"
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

/// The kernels of the best build the chosen level runs (core/isa.h): at
/// avx512vbmi the AVX-512 kernels with VBMI byte lookups, below it AVX2's.
const NoiseKernels& noiseKernels();

/// The kernels of one build (isa::kBuildNames); null where this program or
/// CPU lacks it.
const NoiseKernels* noiseKernelsFor(const char* build);

TEXBAKE_PER_ISA_TABLES(NoiseKernels, kNoiseKernels)

}  // namespace texbake

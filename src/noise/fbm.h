#pragma once
// Fractional Brownian motion and turbulence over batches, with pbrt's
// antialiasing: the octave count is clamped by the filter width, the last
// octave faded by its fractional part.

#include <cstddef>
#include <vector>

#include "noise/noise.h"
#include "core/sample_batch.h"
#include "texbake/vecmath.h"

namespace texbake {

struct OctaveSettings {
    const NoiseLattice* lattice = nullptr;
    NoisePeriod period;       ///< with a period, octaves use lacunarity 2 so each tiles
    float omega = 0.5f;       ///< amplitude ratio between octaves (roughness)
    int maxOctaves = 8;
    bool clamp = true;        ///< false: every octave at full weight (aamode none, --reference)
    bool filter = false;      ///< average the octaves near the footprint's size over it (octaveSumFiltered)
    bool turbulence = false;  ///< sum of |noise| (wrinkled) instead of noise (fbm)
    float absMean = kAbsNoiseMean;  ///< turbulence: stand-in for octaves finer than the filter
    double lacunarity() const { return period.any() ? 2.0 : 1.99; }
};

/// Scratch arrays for octaveSum, reused between calls.
struct OctaveScratch {
    std::vector<float> n;  ///< octaves per sample
};

/// out[i] = FBm or turbulence at scale·p[i], with the filter footprint of
/// scale·dpdx[i], scale·dpdy[i] (pbrt's FBm/Turbulence, with turbulence's
/// double-counted octave fixed).
void octaveSum(const OctaveSettings& s, const TexCoord3D& tc, double scale, float* out, size_t n, OctaveScratch& w);

/// octaveSum over the points M·p[i] with footprints M·dpdx[i], M·dpdy[i] of
/// the batch's own geometry: a solid mapping fused into the sum, giving to
/// the bit what octaveSum gives over that mapping's map3D output, without
/// writing and re-reading its six arrays.
void octaveSumAffine(const OctaveSettings& s, const Transform& m, const SampleBatch& b, double scale, float* out,
                     OctaveScratch& w);

/// octaveSumFiltered's grid spacing in cells and its most points per octave,
/// chosen on two scenes of their own (an fbm and a wrinkled plane, neither in
/// `texbake bench`'s suite): spacing 0.5–0.7 and 8–16 points gave RMSE
/// 0.010–0.014 (clamp 0.063) at 2.1–2.8× the clamp's time; 0.5 and 12 gave
/// 0.0114 at 2.3–2.45×, and letting octaves 0 and 1 take 4× and 2× as many
/// points (long footprints at the horizon) 0.0093 at 2.6×.
constexpr float kFilterSpacing = 0.5f;
constexpr float kFilterMaxPoints = 12.0f;

/// FBm or turbulence averaged over each sample's footprint, octave by
/// octave: the footprint is the parallelogram p + s·dpdx + t·dpdy, s, t in
/// [−½, ½] (the pixel, to first order). An octave whose footprint spans less
/// than kFilterSpacing cells along both edges is taken at the centre; a wider
/// one is the mean of a midpoint grid over the parallelogram with at most
/// kFilterSpacing cells between points; one that would need more than
/// kFilterMaxPoints points (octave 0: 4×, octave 1: 2× as many) is replaced by
/// its mean over space (0, or absMean for turbulence), faded to it over the last
/// factor of two. No footprint gives more than 4·kFilterMaxPoints points an
/// octave; zero differentials give pbrt's sum with every octave, to the bit.
void octaveSumFiltered(const OctaveSettings& s, const TexCoord3D& tc, double scale, float* out, size_t n);

/// The exact derivatives of octaveSum's result along the surface: with
/// `along.dpdx` = ∂p/∂u and `along.dpdy` = ∂p/∂v (texture space), ddu[i] =
/// ∇(sum) · ∂p/∂u, likewise ddv. The octave weights (the clamp) depend on the
/// footprint, not on p, so they are constants here; turbulence's |noise|
/// differentiates to sign(noise)·∇noise, its stand-in mean for finer octaves
/// to 0. The gradient of each octave is noiseGradient's, analytic.
void octaveSumGradient(const OctaveSettings& s, const TexCoord3D& tc, double scale, const TexCoord3D& along,
                       float* ddu, float* ddv, size_t n);

/// The number of octaves a footprint allows: clamp(−1 − ½·log2(max(|dpdx|², |dpdy|²)), 0, maxOctaves).
/// Zero differentials give maxOctaves; huge or NaN ones give 0.
float octaveCount(float dx2, float dy2, int maxOctaves);

}  // namespace texbake

#pragma once
// Perlin's improved noise (Perlin 2002, "Improving Noise"), with pbrt's
// variant of the gradient set and seeded permutations.

#include <cstddef>
#include <cstdint>

namespace texbake {

enum class NoiseVariant {
    Perlin,  ///< Perlin's 2002 reference: 12 edge gradients padded to 16
    Pbrt,    ///< pbrt-v3/v4's Noise: hashes 13 and 14 pick other gradients
};

/// A permutation of 0..255, repeated to 512 entries, and the gradient rule.
struct NoiseLattice {
    uint8_t perm[512];
    int32_t perm32[512];  ///< the same, widened for vector gathers
    /// The variant's 16 gradients as vectors: grad(h, x, y, z) equals
    /// gradient[0][h]·x + gradient[1][h]·y + gradient[2][h]·z (entries 0, ±1)
    /// up to the sign of a zero result.
    alignas(64) float gradient[3][16];
    NoiseVariant variant = NoiseVariant::Perlin;
};

/// Seed 0 is Perlin's published table; other seeds are Fisher–Yates shuffles
/// driven by a fixed hash of the seed. Tables are built once and kept.
const NoiseLattice& noiseLattice(int64_t seed, NoiseVariant variant);

/// Lattice periods per axis, in cells; 0 means the table's own period, 256.
struct NoisePeriod {
    int64_t x = 0, y = 0, z = 0;
    bool any() const { return x || y || z; }
};

/// Noise at one point. Any finite double is handled exactly: the lattice
/// cell is taken modulo 256 in double, the fraction kept in double until it
/// is in [0, 1). A non-finite coordinate gives 0 (the value at lattice points).
float noise(const NoiseLattice& lattice, double x, double y, double z, const NoisePeriod& period = {});

/// The exact gradient of noise() at a point (∂/∂x, ∂/∂y, ∂/∂z); zero
/// where noise() gives 0 for a non-finite coordinate.
struct NoiseGradient {
    double dx = 0, dy = 0, dz = 0;
};
NoiseGradient noiseGradient(const NoiseLattice& lattice, double x, double y, double z, const NoisePeriod& period = {});

/// Noise at n points.
void noise(const NoiseLattice& lattice, const double* x, const double* y, const double* z, float* out, size_t n,
           const NoisePeriod& period = {});

/// fBm at n points with every octave at full weight (no filter clamp):
/// out[i] = Σₖ<octaves ωᵏ · noise(λᵏ · p[i]), λ = lacunarity, ω = omega.
/// The same kernel as the fbm node with aamode "none".
void fbm(const NoiseLattice& lattice, const double* x, const double* y, const double* z, float* out, size_t n,
         int octaves, double lacunarity = 1.99, float omega = 0.5f);

/// The mean of |noise| over space for Perlin's gradients: 0.2203, measured
/// over 2·10⁶ random points by the test "noise stays inside its true range"
/// (standard error 2·10⁻⁴; pbrt-notes.md gives ≈ 0.22). Turbulence adds it
/// for each octave finer than the filter; pbrt uses 0.2.
constexpr float kAbsNoiseMean = 0.2203f;

}  // namespace texbake

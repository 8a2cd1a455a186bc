#pragma once
// EWA's inner loops as jobs: one job is one ellipse on one pyramid level,
// set up by MipMap (axes, level, centre, reference texel) and summed here.
// A batch of jobs runs on the AVX-512 kernel (8 jobs in the lanes of one
// register, each lane walking its own rows and texels) or one at a time on
// the scalar loop; both perform the same IEEE operations in the same order
// for every job, so they give the same bits.

#include <cstddef>
#include <vector>

#include "core/isa_family.h"
#include "image/mipmap.h"

namespace texbake {

constexpr int kEwaTableSize = 128;

/// i modulo size, in [0, size); no division for the usual i already inside.
inline int wrapRepeat(int i, int size) {
    if (unsigned(i) < unsigned(size)) return i;
    i %= size;
    return i < 0 ? i + size : i;
}

/// ⌊v⌋ and ⌈v⌉ for |v| < 2³¹ without a libm call (the library's baseline
/// x86-64 has no rounding instruction).
inline int floorSmall(double v) {
    int i = int(v);
    return i - (v < i);
}
inline int ceilSmall(double v) {
    int i = int(v);
    return i + (v > i);
}

/// pbrt's Gaussian EWA weights: exp(−α r²) − exp(−α), α = 2, for r² in [0, 1].
const float* ewaWeightTable();

/// The ellipse's axes are the footprint's axes times this. pbrt puts the
/// ellipse's edge (r = 1) one differential out, so its weights spread more
/// than the pixel does: over the unit disk, w = exp(−2r²) − exp(−2) has a
/// second moment per axis of ½·∫r³w dr / ∫r w dr = 0.136080, the pixel's box
/// 1/12; scaling the axes by √((1/12)/0.136080) gives the filter the box's
/// spread (tests/image/test_image.cpp integrates the moment independently).
constexpr double kEwaFootprintScale = 0.7825494033487855;

struct EwaJob {
    const float* texels = nullptr;  ///< the level's texels
    int w = 0, h = 0, nc = 1;
    Wrap wrap = Wrap::Repeat;
    double x = 0, y = 0;            ///< centre in texels (−½ applied)
    double A = 0, B = 0, C = 0;     ///< the ellipse A x² + B x y + C y² < 1
    double inv2A = 0;               ///< 1 / (2A)
    int t0 = 0, t1 = -1;            ///< rows to visit
    float ref[4] = {0, 0, 0, 0};    ///< sums are taken as offsets from this texel
};

struct EwaResult {
    float sum[4] = {0, 0, 0, 0};
    float wsum = 0;
    int visited = 0;
};

/// MipMap::ewaBatch's temporaries, kept from batch to batch by its caller.
struct EwaScratch {
    std::vector<EwaAxes> axes;
    std::vector<EwaEllipse> ellipses;  ///< per level k and lookup i at k·n + i
    std::vector<MipMap::EwaPlan> plans;
    std::vector<EwaJob> jobs;
    std::vector<EwaResult> results;
    std::vector<int> jobOf;  ///< per lookup and level: index into jobs, −1 = done directly
    std::vector<float> direct;
    std::vector<char> planned;
};

/// The scalar loop: the definition of a job's result.
void ewaRunScalar(const EwaJob& job, EwaResult& result);

/// Runs n jobs with the best build the chosen level runs (core/isa.h).
void ewaRun(const EwaJob* jobs, size_t n, EwaResult* results);

/// The EWA family (core/isa_family.h): the scalar job loop (base, in
/// ewa.cpp) and, from x86-64-v4 on, eight jobs at a time (ewa_avx512.inc).
struct EwaKernels {
    const char* isa;
    void (*run)(const EwaJob* jobs, size_t n, EwaResult* results);
};

const EwaKernels& ewaKernels();
const EwaKernels* ewaKernelsFor(const char* build);

TEXBAKE_PER_ISA_TABLES(EwaKernels, kEwaKernels)

}  // namespace texbake

#pragma once
// The vectorised hot loops, compiled once per instruction set (SSE2, AVX2,
// AVX-512) and picked at run time. Every variant performs the same IEEE
// operations in the same order (no FMA contraction, no fast-math), so all
// give the same bits; TEXBAKE_ISA=sse2|avx2|avx512 forces a lower one.

#include <cstddef>

#include "texbake/noise.h"

namespace texbake {

struct NoiseKernels {
    const char* isa;
    void (*noise)(const NoiseLattice&, const double* x, const double* y, const double* z, float* out, size_t n,
                  const NoisePeriod& period);
};

/// The kernels for the best instruction set this CPU has (or TEXBAKE_ISA).
const NoiseKernels& noiseKernels();

/// Kernels of one instruction set; null when this build or CPU lacks it.
const NoiseKernels* noiseKernelsFor(const char* isa);

namespace sse2 { extern const NoiseKernels kNoiseKernels; }
namespace avx2 { extern const NoiseKernels kNoiseKernels; }
namespace avx512 { extern const NoiseKernels kNoiseKernels; }

}  // namespace texbake

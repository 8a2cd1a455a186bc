#pragma once
// The sub-sampling loops behind subsampleBatch (textures/pattern.h), built
// once per instruction set like the camera and noise loops
// (src/textures/subsample.inc) and chosen with them. They fill arrays that
// subsampleBatch has sized; the same operations in every build, so the
// same bits.

#include <cstddef>
#include <cstdint>

#include "core/isa_family.h"

namespace texbake {

struct SampleBatch;

struct SubsampleKernels {
    const char* isa;
    /// strata² sub-samples of every sample of `in` into `out` (sized), each
    /// jittered in its stratum by hash32(pixel ^ key[j]) (key: the stratum's
    /// part of the hash, see pattern.cpp) and its Gaussian weight into
    /// `weight` (sized).
    void (*uniform)(const SampleBatch& in, int strata, const uint32_t* key, SampleBatch& out, float* weight);
    /// strata[i]² sub-samples of sample i, jittered as above, or at the
    /// strata's centres where key is null; no weights.
    void (*perSample)(const SampleBatch& in, const uint8_t* strata, const uint32_t* key, SampleBatch& out);
};

/// The kernels of the best build the chosen level runs (core/isa.h).
const SubsampleKernels& subsampleKernels();
/// Kernels of one instruction set; null when this build or CPU lacks it.
const SubsampleKernels* subsampleKernelsFor(const char* isa);

TEXBAKE_PER_ISA_TABLES(SubsampleKernels, kSubsampleKernels)

}  // namespace texbake

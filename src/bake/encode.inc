// The 8-bit sRGB encode loop (bake/encode.h), included by encode_<isa>.cpp
// with TEXBAKE_KERNEL_NS and TEXBAKE_KERNEL_ISA defined (flags in
// CMakeLists.txt). One plain loop the compiler vectorises for the build's
// instruction set (gathers on AVX2 and AVX-512); no library calls and
// nothing that is not inlined, so no function of another build's flags can
// stand in for it.

#include <cstring>

#include "bake/encode.h"

namespace texbake {
namespace TEXBAKE_KERNEL_NS {
namespace {

void srgb8(const float* __restrict x, float bg, const uint8_t* __restrict hit, size_t n, const Srgb8Buckets& table,
           uint8_t* __restrict codes) {
    const uint32_t* __restrict code = table.code;
    const float* __restrict next = table.next;
    constexpr uint32_t kLow = Srgb8Buckets::kLow;
    float low;
    std::memcpy(&low, &kLow, 4);
    for (size_t i = 0; i < n; ++i) {
        const float v = hit[i] ? x[i] : bg;
        uint32_t bits;
        std::memcpy(&bits, &v, 4);
        // Below 2^-13 (and NaN) code 0, from 1 on (and +inf) 255; between,
        // the bucket's code and one step (the bucket index 0 outside, so no
        // lane reads past the table).
        const bool inside = v >= low && v < 1.0f;
        const uint32_t b = inside ? (bits - kLow) >> Srgb8Buckets::kShift : 0;
        const uint32_t c = code[b] + (next[b] <= v ? 1u : 0u);
        codes[i] = uint8_t(inside ? c : (v >= 1.0f ? 255u : 0u));
    }
}

}  // namespace

extern const EncodeKernels kEncodeKernels = {TEXBAKE_KERNEL_ISA, srgb8};

}  // namespace TEXBAKE_KERNEL_NS
}  // namespace texbake

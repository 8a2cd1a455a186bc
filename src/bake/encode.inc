// The 8-bit sRGB encode loop (bake/encode.h), included by encode_<isa>.cpp
// with TEXBAKE_KERNEL_NS and TEXBAKE_KERNEL_ISA defined (flags in
// CMakeLists.txt). One plain loop the compiler vectorises for the build's
// instruction set (gathers on AVX2 and AVX-512); no library calls and
// nothing that is not inlined, so no function of another build's flags can
// stand in for it.

#include <algorithm>
#include <climits>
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

void range(const float* __restrict x, float bg, const uint8_t* __restrict hit, size_t n, RangeKeys& r) {
    int32_t lo = r.lo, hi = r.hi;
    uint32_t below = 0, above = 0, bad = 0;  // a run is at most a tile row
    for (size_t i = 0; i < n; ++i) {
        const float v = hit[i] ? x[i] : bg;
        int32_t bits;
        std::memcpy(&bits, &v, 4);
        const bool finite = (bits & 0x7f800000) != 0x7f800000;
        // orderKey's formula, written out: the header's inline function would
        // be a weak symbol of this per-ISA object (tests/check_isa_objects.sh).
        const int32_t key = bits < 0 ? bits ^ 0x7fffffff : bits;
        lo = std::min(lo, finite ? key : INT32_MAX);  // min/max reductions: they vectorise
        hi = std::max(hi, finite ? key : INT32_MIN);
        below += finite & (v < 0.0f);
        above += finite & (v > 1.0f);
        bad += !finite;
    }
    r.lo = lo;
    r.hi = hi;
    r.below += below;
    r.above += above;
    r.nonFinite += bad;
}

}  // namespace

extern const EncodeKernels kEncodeKernels = {TEXBAKE_KERNEL_ISA, srgb8, range};

}  // namespace TEXBAKE_KERNEL_NS
}  // namespace texbake

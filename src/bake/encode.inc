// The encode loops (bake/encode.h), built once per instruction set
// (texbake_isa_family in CMakeLists.txt: TEXBAKE_KERNEL_NS and
// TEXBAKE_KERNEL_ISA defined, the build's flags from cmake/texbakeIsa.cmake). One plain loop the compiler vectorises for the build's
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

/// Imath's float → half conversion without F16C (imath_float_to_half, the
/// one bake.cpp's baseline build uses), branch-free so that it vectorises:
/// round to nearest even, a NaN's top ten mantissa bits kept (at least one
/// set), below half the smallest denormal a signed zero — except that a
/// finite value beyond half's range saturates at ±65504 (Imath: ±∞; see
/// halfSaturated in bake.cpp), and only ±∞ stays infinite.
void halfBits(const float* __restrict x, float bg, const uint8_t* __restrict hit, size_t n,
              uint16_t* __restrict bits) {
    for (size_t i = 0; i < n; ++i) {
        const float v = hit[i] ? x[i] : bg;
        uint32_t u;
        std::memcpy(&u, &v, 4);
        const uint32_t ui = u & 0x7fffffffu, sign = (u >> 16) & 0x8000u;
        const uint32_t t = ui - 0x38000000u;
        const uint32_t normal = (t + 0x00000fffu + ((t >> 13) & 1u)) >> 13;
        const uint32_t mant = (ui & 0x7fffffu) >> 13;
        const uint32_t special = 0x7c00u | (ui == 0x7f800000u ? 0u : mant | (mant == 0u ? 1u : 0u));
        // A denormal half: the exponent is 0x66 to 0x70 there, the shift 14 to
        // 24 (any in-range shift elsewhere: those lanes are not selected).
        const uint32_t e = ui >> 23;
        const uint32_t shift = e >= 0x66u && e <= 0x70u ? 0x7eu - e : 24u;
        const uint32_t m = 0x800000u | (ui & 0x7fffffu);
        const uint32_t r = m << (32u - shift);
        uint32_t d = m >> shift;
        d += r > 0x80000000u || (r == 0x80000000u && (d & 1u)) ? 1u : 0u;
        const uint32_t h = ui >= 0x7f800000u ? special
                           : ui > 0x477fefffu ? 0x7bffu
                           : ui >= 0x38800000u ? normal
                           : ui < 0x33000001u ? 0u
                                              : d;
        bits[i] = uint16_t(sign | h);
    }
}

}  // namespace

extern const EncodeKernels kEncodeKernels = {TEXBAKE_KERNEL_ISA, srgb8, range, halfBits};

}  // namespace TEXBAKE_KERNEL_NS
}  // namespace texbake

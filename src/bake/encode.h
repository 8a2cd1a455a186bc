#pragma once
// The encode loops over a run of values, built once per instruction set
// (src/bake/encode.inc) and chosen by what it needs (core/isa.h): the 8-bit sRGB
// codes (bake.cpp's table, see Srgb8Table there; on AVX2 and AVX-512 its
// lookups are gathers), the value range, and the half bits. The same
// operations on every build, so the same results.

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "core/isa_family.h"

namespace texbake {

/// What the loop reads of the table: for bucket b (the floats of [2^-13, 1)
/// in runs of 2^14 bit patterns), the code at its first float and the next
/// code's threshold, with at most one threshold inside any bucket.
struct Srgb8Buckets {
    static constexpr uint32_t kLow = 0x39000000u;  ///< 2^-13: every code below is 0
    static constexpr int kShift = 14;
    const uint32_t* code;  ///< the code at bucket b's first float
    const float* next;     ///< the threshold of code[b] + 1
};

/// A float's place in the order of all floats as a signed integer: its bits,
/// a negative one's magnitude bits flipped — so −0 < +0 and the finite
/// floats keep their order; the minimum of keys is then one value whatever
/// order the values come in.
inline int32_t orderKey(float v) {
    int32_t k;
    std::memcpy(&k, &v, 4);
    return k < 0 ? k ^ 0x7fffffff : k;
}
inline float fromOrderKey(int32_t k) {
    const int32_t b = k < 0 ? k ^ 0x7fffffff : k;
    float v;
    std::memcpy(&v, &b, 4);
    return v;
}

/// What the range loop gathers: the order keys of the smallest and largest
/// finite value (INT32_MAX and INT32_MIN while there is none) and counts.
struct RangeKeys {
    int32_t lo = INT32_MAX, hi = INT32_MIN;
    uint64_t below = 0, above = 0, nonFinite = 0;  ///< finite < 0, finite > 1, NaN or ±inf
};

struct EncodeKernels {
    const char* isa;
    /// codes[i] = the 8-bit sRGB code of (hit[i] ? x[i] : bg), i < n.
    void (*srgb8)(const float* x, float bg, const uint8_t* hit, size_t n, const Srgb8Buckets& table,
                  uint8_t* codes);
    /// The values (hit[i] ? x[i] : bg), i < n, folded into r.
    void (*range)(const float* x, float bg, const uint8_t* hit, size_t n, RangeKeys& r);
    /// bits[i] = Imath::half(halfSaturated(hit[i] ? x[i] : bg)).bits() (bake.cpp)
    /// without F16C, i < n.
    void (*half)(const float* x, float bg, const uint8_t* hit, size_t n, uint16_t* bits);
};

/// The kernels of the best build the chosen level runs (core/isa.h).
const EncodeKernels& encodeKernels();
/// Kernels of one instruction set; null when this build or CPU lacks it.
const EncodeKernels* encodeKernelsFor(const char* isa);
/// bake.cpp's table as the loops read it.
const Srgb8Buckets& srgb8Buckets();

TEXBAKE_PER_ISA_TABLES(EncodeKernels, kEncodeKernels)

}  // namespace texbake

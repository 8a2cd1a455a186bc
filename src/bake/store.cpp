// Storing a batch's values into the output images' bytes: the 8-bit sRGB
// table, each dtype's store, a run of pixels channel by channel, the value
// range of what is stored; and the encodings texbake/bake.h declares.

#include "bake/store.h"

#include <Imath/half.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "bake/encode.h"

namespace texbake {

namespace {

using io::dtypeBytes;

/// The 8-bit sRGB code as a table lookup. t[k] (k = 1..255) is the least
/// float v > 0 whose code is at least k, found by bisecting the bit patterns
/// of the positive floats (in the same order as their values) against
/// srgbEncode8Exact; t[0] = 0, t[256] = +inf. The code is a non-decreasing
/// step function of v (the curve and the rounding both are), so it is the
/// number of thresholds at or below v. To find that number without a search,
/// the floats of [2^-13, 1) are cut into buckets of 2^14 consecutive bit
/// patterns (512 per binade) and base[b] is the code at bucket b's first
/// float; a bucket holds at most a threshold or so (at most ~0.11 codes per
/// bucket, near 1), and encode steps over any it holds.
struct Srgb8Table {
    static constexpr uint32_t kLow = Srgb8Buckets::kLow;  // 2^-13: every code below is 0 (t[1] ≈ 1.5e-4)
    static constexpr uint32_t kOne = 0x3f800000u;  // 1.0f: code 255 from here on
    static constexpr int kShift = Srgb8Buckets::kShift;
    static constexpr uint32_t kBuckets = (kOne - kLow) >> kShift;
    float t[257];
    uint32_t base[kBuckets];  ///< the code at bucket b's first float (32 bits: the encode loops gather it)
    float next[kBuckets];     ///< t[base[b] + 1]: read beside base, not after it
    bool oneStep = true;        ///< no bucket holds two thresholds (so the loops need no search)
    Srgb8Buckets buckets{base, next};

    Srgb8Table() {
        t[0] = 0;
        for (int k = 1; k < 256; ++k) {
            uint32_t lo = 1, hi = 0x7f800000u;  // the least positive float, +inf
            while (lo < hi) {
                const uint32_t mid = lo + (hi - lo) / 2;
                if (srgbEncode8Exact(floatOf(mid)) >= k) hi = mid;
                else lo = mid + 1;
            }
            t[k] = floatOf(lo);
        }
        t[256] = INFINITY;
        int code = 0;  // non-decreasing with the bucket: carried from one to the next
        for (uint32_t b = 0; b < kBuckets; ++b) {
            const float v = floatOf(kLow + (b << kShift));
            while (t[code + 1] <= v) ++code;
            base[b] = uint32_t(code);
            next[b] = t[code + 1];
        }
        // The encode loops take one step from a bucket's code: true if the
        // code two above each bucket's starts after the bucket's last float.
        for (uint32_t b = 0; b < kBuckets; ++b) {
            const float last = floatOf(kLow + (b << kShift) + ((1u << kShift) - 1));
            oneStep = oneStep && !(t[std::min(base[b] + 2, 256u)] <= last);
        }
    }
    static float floatOf(uint32_t bits) {
        float v;
        std::memcpy(&v, &bits, 4);
        return v;
    }
    uint8_t encode(float v) const {
        if (!(v >= floatOf(kLow))) return 0;  // below t[1], negative, NaN
        if (!(v < 1.0f)) return 255;          // t[255] < 1, +inf
        uint32_t bits;
        std::memcpy(&bits, &v, 4);
        const uint32_t b = (bits - kLow) >> kShift;
        // A bucket spans at most one code boundary (its width is under a
        // code's in linear everywhere): one step without a branch, which the
        // values' noise would mispredict; the loop after it keeps the answer
        // exact if a bucket ever held two.
        int code = base[b] + (next[b] <= v);
        while (t[code + 1] <= v) ++code;
        return uint8_t(code);
    }
};

const Srgb8Table& srgb8Table() {
    static const Srgb8Table table;
    return table;
}

/// A finite value clamped to half's range, ±65504: a half file holds no
/// value beyond it, and texbake saturates there (as integer files clip to
/// [0, 1]) rather than write ±∞ as Imath's conversion would; ±∞ and NaN are
/// left (nodes give neither: docs/format.md, numerical behaviour).
inline float halfSaturated(float v) { return std::abs(v) <= 3.40282347e38f ? std::clamp(v, -65504.0f, 65504.0f) : v; }

/// Converts one float to the output dtype D and stores it (8-bit sRGB codes
/// by the table).
template <DType D>
inline void encodeAs(bool srgb, float v, uint8_t* dst, const Srgb8Table& srgb8) {
    if constexpr (D == DType::UInt8) {
        if (srgb) {
            *dst = srgb8.encode(v);
            return;
        }
        if (!(v == v)) v = 0;  // NaN
        float q = std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f;
        *dst = uint8_t(q);
    } else if constexpr (D == DType::UInt16) {
        if (!(v == v)) v = 0;
        if (srgb) v = srgbEncode(v);
        uint16_t q = uint16_t(std::clamp(v, 0.0f, 1.0f) * 65535.0f + 0.5f);
        std::memcpy(dst, &q, 2);
    } else if constexpr (D == DType::Half) {
        if (srgb) v = srgbEncode(v);
        Imath::half h(halfSaturated(v));
        uint16_t bits = h.bits();
        std::memcpy(dst, &bits, 2);
    } else {
        if (srgb) v = srgbEncode(v);
        std::memcpy(dst, &v, 4);
    }
}

/// One channel of a run: n values from x (bg where the ray missed), each
/// stored `stride` bytes after the last. SRGB and HALF are template
/// parameters so that the loop has no branch left but the hit select.
template <DType D, bool SRGB, bool HALF>
void encodeChannel(const float* x, float bg, const uint8_t* hit, size_t n, uint8_t* dst, size_t stride,
                   const Srgb8Table& srgb8) {
    if constexpr (D == DType::UInt8 && SRGB && !HALF) {
        if (srgb8.oneStep) {  // the per-ISA loop (bake/encode.h), then the codes to their places
            constexpr size_t kRun = 64;
            uint8_t codes[kRun];
            for (size_t i0 = 0; i0 < n; i0 += kRun) {
                const size_t m = std::min(kRun, n - i0);
                encodeKernels().srgb8(x + i0, bg, hit + i0, m, srgb8.buckets, codes);
                for (size_t j = 0; j < m; ++j) dst[(i0 + j) * stride] = codes[j];
            }
            return;
        }
    }
    if constexpr (D == DType::Half && !SRGB && !HALF) {  // the per-ISA loop, then the bits to their places
        constexpr size_t kRun = 64;
        uint16_t bits[kRun];
        for (size_t i0 = 0; i0 < n; i0 += kRun) {
            const size_t m = std::min(kRun, n - i0);
            encodeKernels().half(x + i0, bg, hit + i0, m, bits);
            for (size_t j = 0; j < m; ++j) std::memcpy(dst + (i0 + j) * stride, &bits[j], 2);
        }
        return;
    }
    for (size_t i = 0; i < n; ++i, dst += stride) {
        const float v = hit[i] ? x[i] : bg;
        if constexpr (HALF)  // the value the file's half channel will hold
            encodeAs<D>(false, float(Imath::half(halfSaturated(SRGB ? srgbEncode(v) : v))), dst, srgb8);
        else
            encodeAs<D>(SRGB, v, dst, srgb8);
    }
}

/// Stores n consecutive pixels of one row: channel values from sample i0
/// on, the background where the camera ray missed; channel by channel.
template <DType D>
void encodeRunAs(const Gathered& out, size_t i0, size_t n, const uint8_t* hit, uint8_t* dst) {
    constexpr size_t bpv = dtypeBytes(D);
    const size_t stride = size_t(out.count) * bpv;
    const Srgb8Table& srgb8 = srgb8Table();
    for (int c = 0; c < out.count; ++c) {
        const float* x = out.c[c] + i0;
        uint8_t* d = dst + size_t(c) * bpv;
        if constexpr (D == DType::Float) {  // only a float file has half channels
            if (out.half[c]) {
                out.srgb[c] ? encodeChannel<D, true, true>(x, out.bg[c], hit + i0, n, d, stride, srgb8)
                            : encodeChannel<D, false, true>(x, out.bg[c], hit + i0, n, d, stride, srgb8);
                continue;
            }
        }
        out.srgb[c] ? encodeChannel<D, true, false>(x, out.bg[c], hit + i0, n, d, stride, srgb8)
                    : encodeChannel<D, false, false>(x, out.bg[c], hit + i0, n, d, stride, srgb8);
    }
}

}  // namespace

void encodeRun(DType dtype, const Gathered& out, size_t i0, size_t n, const uint8_t* hit, uint8_t* dst) {
    switch (dtype) {
        case DType::UInt8: encodeRunAs<DType::UInt8>(out, i0, n, hit, dst); break;
        case DType::UInt16: encodeRunAs<DType::UInt16>(out, i0, n, hit, dst); break;
        case DType::Half: encodeRunAs<DType::Half>(out, i0, n, hit, dst); break;
        case DType::Float: encodeRunAs<DType::Float>(out, i0, n, hit, dst); break;
    }
}

void accumulateRange(const Gathered& out, size_t i0, size_t n, const uint8_t* hit, ValueRange& r) {
    // The per-ISA loop over order keys (bake/encode.h), so the extremes do
    // not depend on the order values come in (−0 below +0).
    RangeKeys k;
    if (r.any) {
        k.lo = orderKey(r.lo);
        k.hi = orderKey(r.hi);
    }
    const EncodeKernels& kernels = encodeKernels();
    for (int c = 0; c < out.count; ++c) kernels.range(out.c[c] + i0, out.bg[c], hit + i0, n, k);
    r.values += uint64_t(n) * out.count;
    r.below += k.below;
    r.above += k.above;
    r.nonFinite += k.nonFinite;
    if (k.lo <= k.hi) {
        r.lo = fromOrderKey(k.lo);
        r.hi = fromOrderKey(k.hi);
        r.any = true;
    }
}

float srgbEncode(float x) {
    if (!(x > 0.0031308f)) return x <= 0 ? (x == x ? 0.0f : x) : 12.92f * x;
    return 1.055f * std::pow(x, 1 / 2.4f) - 0.055f;
}

uint8_t srgbEncode8Exact(float v) {
    if (!(v == v)) v = 0;  // NaN
    const float q = std::clamp(srgbEncode(v), 0.0f, 1.0f) * 255.0f + 0.5f;
    return uint8_t(q);
}

uint8_t srgbEncode8(float v) { return srgb8Table().encode(v); }

const Srgb8Buckets& srgb8Buckets() { return srgb8Table().buckets; }

float srgbDecode(float x) {
    if (x <= 0.04045f) return x / 12.92f;
    return std::pow((x + 0.055f) / 1.055f, 2.4f);
}

void ValueRange::merge(const ValueRange& o) {
    if (o.any) {  // by order key: the same extremes whatever order threads merge in (−0 below +0)
        lo = !any || orderKey(o.lo) < orderKey(lo) ? o.lo : lo;
        hi = !any || orderKey(o.hi) > orderKey(hi) ? o.hi : hi;
        any = true;
    }
    values += o.values;
    below += o.below;
    above += o.above;
    nonFinite += o.nonFinite;
}

ValueRange rangeOf(const BakedImage& img) {
    ValueRange r;
    const size_t n = img.bytes.size() / std::max<size_t>(1, img.bytesPerValue());
    float lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < n; ++i) {
        const float v = img.valueAsFloat(i);
        if (!(v - v == 0.0f)) {
            ++r.nonFinite;
            continue;
        }
        lo = std::min(lo, v);
        hi = std::max(hi, v);
        r.below += v < 0;
        r.above += v > 1;
    }
    r.values = n;
    if (lo <= hi) {
        r.lo = lo;
        r.hi = hi;
        r.any = true;
    }
    return r;
}

size_t BakedImage::bytesPerValue() const { return dtypeBytes(dtype); }

float BakedImage::valueAsFloat(size_t i) const {
    const uint8_t* p = bytes.data() + i * bytesPerValue();
    switch (dtype) {
        case DType::UInt8: return *p / 255.0f;
        case DType::UInt16: {
            uint16_t q;
            std::memcpy(&q, p, 2);
            return q / 65535.0f;
        }
        case DType::Half: {
            uint16_t bits;
            std::memcpy(&bits, p, 2);
            Imath::half h;
            h.setBits(bits);
            return float(h);
        }
        case DType::Float: {
            float f;
            std::memcpy(&f, p, 4);
            return f;
        }
    }
    return 0;
}

}  // namespace texbake

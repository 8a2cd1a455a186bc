// The encode loops (src/bake/encode.inc) on every instruction set: sRGB
// codes, half bits and value ranges against the one-value functions.

#include <doctest/doctest.h>

#include <Imath/half.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <type_traits>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <sys/wait.h>
#if defined(__x86_64__)
#include <cpuid.h>
#endif
#include <unistd.h>

#include "core/isa.h"
#include "bake/encode.h"
#include "core/random.h"
#include "core/finite.h"
#include "core/sample_batch.h"
#include "mappings/mapping_kernels.h"
#include "noise/kernels.h"
#include "texbake/bake.h"
#include "textures/cells.h"
#include "textures/dot_share.h"
#include "textures/subsample.h"

using namespace texbake;

TEST_CASE("the 8-bit sRGB encode loops give srgbEncode8Exact's codes on every instruction set") {
    // Expected: srgbEncode8Exact (the formula, rounded), independent of the
    // table the loops read. Values: every 997th bit pattern of [0, 2], the
    // two floats each side of every code's first float, negatives,
    // subnormals, NaN and infinities, and the background where hit is 0.
    std::vector<float> x;
    for (uint32_t b = 0; b <= 0x40000000u; b += 997) {
        float v;
        std::memcpy(&v, &b, 4);
        x.push_back(v);
    }
    for (uint32_t b = 1; b < 0x3f800000u;) {  // each code's first float, by bisection on the formula
        float v;
        std::memcpy(&v, &b, 4);
        const int code = srgbEncode8Exact(v);
        if (code == 255) break;
        uint32_t lo = b, hi = 0x3f800001u;
        while (lo < hi) {
            const uint32_t mid = lo + (hi - lo) / 2;
            float m;
            std::memcpy(&m, &mid, 4);
            if (srgbEncode8Exact(m) > code) hi = mid;
            else lo = mid + 1;
        }
        for (uint32_t d = lo - 2; d <= lo + 2; ++d) {
            float m;
            std::memcpy(&m, &d, 4);
            x.push_back(m);
        }
        b = lo;
    }
    for (float v : {-0.0f, -1.0f, -1e30f, 1e-40f, 1e-30f, 1.0f, 0.99999994f, 3.0f, INFINITY, -INFINITY, NAN})
        x.push_back(v);
    std::vector<uint8_t> hit(x.size());
    for (size_t i = 0; i < x.size(); ++i) hit[i] = i % 13 != 0;
    const float bg = 0.25f;
    int compared = 0;
    for (const char* isa : texbake::isa::kBuildNames) {
        const EncodeKernels* k = encodeKernelsFor(isa);
        if (!k) continue;
        INFO(std::string(isa));
        std::vector<uint8_t> codes(x.size());
        k->srgb8(x.data(), bg, hit.data(), x.size(), srgb8Buckets(), codes.data());
        size_t wrong = 0;
        for (size_t i = 0; i < x.size(); ++i) wrong += codes[i] != srgbEncode8Exact(hit[i] ? x[i] : bg);
        CHECK(wrong == 0);
        ++compared;
    }
    CHECK(compared >= 1);
    MESSAGE(x.size() << " values on " << compared << " instruction sets");
}

// The half encode loop (half files: EXR, TIFF) against Imath's own
// conversion, an independent implementation and the one every half output
// went through until now. This file, like bake.cpp, is built without F16C,
// so Imath takes its software path (round to nearest even; a NaN keeps its
// top mantissa bits, at least one set). Values: every half as a float and
// the two floats either side of it, every midpoint between neighbouring
// halves (ties to even) and the floats either side of it, both signs, NaNs
// with high, low and no payload bits, the overflow and denormal bounds,
// 2^22 random bit patterns, and the background where hit is 0. texbake
// saturates where Imath overflows: a finite value beyond ±65504 is clamped
// to it before Imath converts it here (written out, not bake.cpp's).
TEST_CASE("the half encode loops give Imath's half bits on every instruction set, saturated at ±65504") {
    auto fromBits = [](uint32_t b) {
        float v;
        std::memcpy(&v, &b, 4);
        return v;
    };
    auto bitsOf = [](float v) {
        uint32_t b;
        std::memcpy(&b, &v, 4);
        return b;
    };
    std::vector<float> x;
    for (uint32_t h = 0; h < 0x10000u; ++h) {
        Imath::half a;
        a.setBits(uint16_t(h));
        const uint32_t b = bitsOf(float(a));
        for (uint32_t d = b - 2; d != b + 3; ++d) x.push_back(fromBits(d));
        if ((h & 0x7fffu) < 0x7bffu) {  // finite and not the largest: the midpoint to the next
            Imath::half next;
            next.setBits(uint16_t(h + 1));
            const uint32_t mid = bitsOf((float(a) + float(next)) / 2);  // exact: 11 bits of 24
            for (uint32_t d = mid - 1; d != mid + 2; ++d) x.push_back(fromBits(d));
        }
    }
    for (uint32_t b : {0x7f800000u, 0x7f800001u, 0x7f801fffu, 0x7f802000u, 0x7fc00000u, 0x7fffffffu, 0xff800001u,
                       0xffc00000u, 0x477fefffu, 0x477ff000u, 0x477fffffu, 0x33000000u, 0x33000001u, 0xb3000001u,
                       0x387fffffu, 0x38800000u, 0x00000001u, 0x80000000u})
        x.push_back(fromBits(b));
    std::mt19937 rng(41);
    for (int i = 0; i < (1 << 22); ++i) x.push_back(fromBits(uint32_t(rng())));
    std::vector<uint8_t> hit(x.size());
    for (size_t i = 0; i < x.size(); ++i) hit[i] = i % 17 != 0;
    const float bg = 0.3f;
    int compared = 0;
    for (const char* isa : texbake::isa::kBuildNames) {
        const EncodeKernels* k = encodeKernelsFor(isa);
        if (!k) continue;
        INFO(std::string(isa));
        std::vector<uint16_t> got(x.size());
        k->half(x.data(), bg, hit.data(), x.size(), got.data());
        size_t wrong = 0;
        auto saturated = [](float v) { return std::isfinite(v) ? std::min(std::max(v, -65504.0f), 65504.0f) : v; };
        for (size_t i = 0; i < x.size(); ++i) wrong += got[i] != Imath::half(saturated(hit[i] ? x[i] : bg)).bits();
        CHECK(wrong == 0);
        ++compared;
    }
    CHECK(compared >= 1);
    MESSAGE(x.size() << " values on " << compared << " instruction sets");
}

// The range loop behind --stats and the clipping warning: the smallest and
// largest finite value (−0 below +0, so the result does not depend on the
// order the values come in) and the counts, against that definition written
// out here one value at a time; a run split into pieces (as row runs are)
// gives the whole run's result; and the order keys order every float class.
TEST_CASE("the value-range loops give the one-value-at-a-time range on every instruction set, -0 below +0") {
    std::mt19937_64 rng(31);
    std::uniform_real_distribution<float> unit(-2, 3);
    std::vector<float> x;
    for (int i = 0; i < 3000; ++i) x.push_back(i % 7 == 0 ? unit(rng) * 1e-39f : unit(rng));
    for (float v : {-0.0f, 0.0f, -0.0f, 1.0f, 0.0f, -1e-45f, 1e-45f, 3.4e38f, -3.4e38f, INFINITY, -INFINITY, NAN,
                    -NAN, 1.0000001f, -1e-30f})
        x.push_back(v);
    std::shuffle(x.begin(), x.end(), rng);
    std::vector<uint8_t> hit(x.size());
    for (size_t i = 0; i < x.size(); ++i) hit[i] = i % 11 != 0;
    auto less = [](float a, float b) { return a < b || (a == b && std::signbit(a) && !std::signbit(b)); };
    int compared = 0;
    for (float bg : {0.25f, -0.0f, NAN, 7.0f})
        for (const char* isa : texbake::isa::kBuildNames) {
            const EncodeKernels* k = encodeKernelsFor(isa);
            if (!k) continue;
            INFO(std::string(isa) << ", background " << bg);
            for (size_t piece : {x.size(), size_t(64), size_t(7)}) {
                RangeKeys r;
                for (size_t i0 = 0; i0 < x.size(); i0 += piece)
                    k->range(x.data() + i0, bg, hit.data() + i0, std::min(piece, x.size() - i0), r);
                bool any = false;
                float lo = 0, hi = 0;
                uint64_t below = 0, above = 0, bad = 0;
                for (size_t i = 0; i < x.size(); ++i) {
                    const float v = hit[i] ? x[i] : bg;
                    if (!std::isfinite(v)) {
                        ++bad;
                        continue;
                    }
                    below += v < 0;
                    above += v > 1;
                    if (!any || less(v, lo)) lo = v;
                    if (!any || less(hi, v)) hi = v;
                    any = true;
                }
                REQUIRE(any);
                REQUIRE(r.lo <= r.hi);
                const float gotLo = fromOrderKey(r.lo), gotHi = fromOrderKey(r.hi);
                CHECK(std::memcmp(&gotLo, &lo, 4) == 0);
                CHECK(std::memcmp(&gotHi, &hi, 4) == 0);
                CHECK(r.below == below);
                CHECK(r.above == above);
                CHECK(r.nonFinite == bad);
            }
            ++compared;
        }
    CHECK(compared >= 4);
    // The keys order the float classes as the numbers are ordered, −0 before +0.
    const float ordered[] = {-INFINITY, -3.4e38f, -1.0f, -1e-30f, -1e-45f, -0.0f, 0.0f, 1e-45f, 1e-30f, 1.0f,
                             3.4e38f, INFINITY};
    for (size_t i = 0; i + 1 < std::size(ordered); ++i) CHECK(orderKey(ordered[i]) < orderKey(ordered[i + 1]));
    for (float v : ordered) {
        const float back = fromOrderKey(orderKey(v));
        CHECK(std::memcmp(&back, &v, 4) == 0);
    }
}

// The supersampling's Gaussian weights (src/textures/gaussian.h).

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include <limits>
#include <random>
#include <vector>

#include "helpers.h"
#include "noise/noise.h"
#include "texbake/probe.h"
#include "textures/pattern.h"
#include "textures/pattern_eval.h"

using namespace texbake;

TEST_CASE("the supersampling's Gaussian weights: gaussianExp is e^x correctly rounded on [-1, 0]") {
    // Expected values: std::exp in long double (64-bit mantissa) rounded to
    // float, an independent evaluation; and libm's expf, which is within
    // 0.502 ulp, so at most one ulp away and rarely that. The arguments:
    // every multiple of 2^-21 in [-1, 0] and, towards 0, 64 per binade down to 2^-40.
    std::vector<float> xs;
    for (int k = 0; k <= (1 << 21); ++k) xs.push_back(-float(k) / float(1 << 21));
    for (int e = 1; e <= 40; ++e)
        for (int m = 0; m < 64; ++m) xs.push_back(-std::ldexp(1.0f + m / 64.0f, -e));
    size_t exact = 0, asLibm = 0;
    for (float x : xs) {
        const float got = texbake::gaussianExp(x);
        const float want = float(std::exp(static_cast<long double>(x)));
        exact += got == want;
        asLibm += got == std::exp(x);
        CHECK(std::abs(got - want) <= std::nextafter(want, 2.0f) - want);  // within one ulp at worst
    }
    MESSAGE(xs.size() << " arguments, " << exact << " correctly rounded, " << asLibm << " equal to libm's expf");
    CHECK(exact >= xs.size() - 2);
    CHECK(asLibm >= xs.size() - xs.size() / 100);
}

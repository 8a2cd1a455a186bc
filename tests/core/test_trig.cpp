// core/trig.h against long double libm (x87, 64-bit significands: its sinl,
// cosl and atan2l are accurate far beyond double), in units in the last
// place of the double result, over random arguments of many magnitudes and
// the hard ones: near multiples of π/2 and of π/4, signed zeros, tiny and
// subnormal values, equal magnitudes, every octant.

#include <doctest/doctest.h>

#include <cfloat>
#include <cmath>
#include <random>
#include <vector>

#include "core/trig.h"

namespace {

/// |got − want| in units of the last place of want rounded to double.
double ulpsOff(double got, long double want) {
    const double w = double(want);
    const double ulp = std::nextafter(std::abs(w), INFINITY) - std::abs(w);
    const double u = ulp > 0 ? ulp : DBL_TRUE_MIN;
    return double(std::abs((long double)got - want) / (long double)u);
}

volatile double sink;  ///< keeps the unchecked calls below from being dropped

bool sameBits(double a, double b) { return std::signbit(a) == std::signbit(b) && (a == b || (a != a && b != b)); }

}  // namespace

TEST_CASE("sin and cos by reduction and Taylor series: within 3 ulp of long double libm up to 1e6") {
    std::mt19937_64 rng(11);
    std::vector<double> xs;
    for (double range : {1e-8, 1e-3, 0.7, 3.2, 7.0, 100.0, 1e4, 1e6}) {
        std::uniform_real_distribution<double> d(-range, range);
        for (int i = 0; i < 100000; ++i) xs.push_back(d(rng));
    }
    // Near k·π/2 (where the reduction cancels) and k·π/4 (where sin and cos swap).
    const long double pio4 = 0.785398163397448309615660845819875721L;
    for (int k = -4000; k <= 4000; ++k)
        for (int s = -3; s <= 3; ++s) xs.push_back((s == 0 ? double(k * pio4) : std::nextafter(double(k * pio4), s * INFINITY)) + s * 1e-17 * k);
    for (double k : {636618.0, 636000.0, 100000.0, 355.0, 710.0})  // 355 and 710: close to multiples of π
        for (int s = -2; s <= 2; ++s) xs.push_back(double(k * 2 * pio4) + s * 1e-9);
    for (double x : {0.0, -0.0, DBL_TRUE_MIN, -DBL_TRUE_MIN, DBL_MIN, 1e-300, 1e6, -1e6}) xs.push_back(x);
    double worstS = 0, worstC = 0;
    size_t checkedDiffer = 0;
    for (double x : xs) {
        if (!texbake::trig::sinCosCovers(x)) REQUIRE(texbake::trig::sinCosCovers(x));
        double s, c;
        texbake::trig::sinCosFast(x, s, c);
        worstS = std::max(worstS, ulpsOff(s, sinl((long double)x)));
        worstC = std::max(worstC, ulpsOff(c, cosl((long double)x)));
        // The checked forms give the same bits where the polynomials cover x.
        checkedDiffer += !sameBits(texbake::trig::sinD(x), s) || !sameBits(texbake::trig::cosD(x), c);
        if (x == 0) CHECK(sameBits(s, x));  // sin ±0 = ±0
    }
    CHECK(checkedDiffer == 0);
    MESSAGE(xs.size() << " arguments: sin within " << worstS << " ulp, cos within " << worstC << " ulp");
    // The reduction's two roundings (of r, then of its tail) cost up to about
    // an ulp more than libm's, largest where |r| is just below a power of two.
    CHECK(worstS <= 3);
    CHECK(worstC <= 3);
    // The unchecked form on what it does not cover: some value and no
    // undefined behaviour, which the sanitizer build's run of this case
    // checks (it aborted on the quadrant's int conversion of a NaN before
    // that was guarded); loops compute every lane and discard these.
    for (double x : {1e7, -1e300, double(INFINITY), double(NAN)}) {
        double s, c;
        texbake::trig::sinCosFast(x, s, c);
        sink = s + c;
    }
    // Beyond the reduction's reach and off the reals: libm's answers.
    for (double x : {1e6 * (1 + 1e-15), 1e7, -3e15, 1e300, double(INFINITY), double(-INFINITY), double(NAN)}) {
        CHECK(!texbake::trig::sinCosCovers(x));
        CHECK(sameBits(texbake::trig::sinD(x), std::sin(x)));
        CHECK(sameBits(texbake::trig::cosD(x), std::cos(x)));
    }
}

TEST_CASE("atan2 by quarter-point reduction and Taylor series: within 3 ulp of long double libm, atan2's zeros") {
    std::mt19937_64 rng(12);
    std::uniform_real_distribution<double> unit(-1, 1), expo(-300, 300);
    std::vector<std::pair<double, double>> ps;
    for (int i = 0; i < 400000; ++i) {
        // Magnitudes from 1e-300 to 1e300, ratios from tiny to huge.
        const double a = unit(rng) * std::pow(10.0, expo(rng) * (i % 3 == 0 ? 1 : 0.01));
        const double b = unit(rng) * std::pow(10.0, expo(rng) * (i % 3 == 0 ? 1 : 0.01));
        ps.push_back({a, b});
    }
    // |y| = |x| (the octant boundaries), t at the reduction's quarter points and midway between them.
    for (double t : {0.0, 0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0})
        for (double sy : {1.0, -1.0})
            for (double sx : {1.0, -1.0})
                for (int s = -2; s <= 2; ++s) {
                    const double tt = s == 0 ? t : std::nextafter(t, s * INFINITY);
                    ps.push_back({sy * tt * 3.5, sx * 3.5});
                    ps.push_back({sy * 3.5, sx * tt * 3.5});
                }
    for (double z : {0.0, -0.0})
        for (double w : {0.0, -0.0, 1.0, -1.0, DBL_TRUE_MIN, -DBL_TRUE_MIN}) ps.push_back({z, w}), ps.push_back({w, z});
    ps.push_back({DBL_TRUE_MIN, DBL_MAX});
    ps.push_back({DBL_MAX, DBL_TRUE_MIN});
    ps.push_back({-DBL_MAX, -DBL_MAX});
    double worst = 0;
    size_t checkedDiffer = 0;
    for (auto [y, x] : ps) {
        const double got = texbake::trig::atan2Fast(y, x);
        const long double want = atan2l((long double)y, (long double)x);
        worst = std::max(worst, ulpsOff(got, want));
        checkedDiffer += !sameBits(texbake::trig::atan2D(y, x), got);
        if (y == 0 || x == 0) CHECK(sameBits(got, std::atan2(y, x)));  // ±0, ±π/2, ±π exactly as libm
    }
    CHECK(checkedDiffer == 0);
    MESSAGE(ps.size() << " pairs: atan2 within " << worst << " ulp");
    // Likewise atan2Fast off the finite pairs: the table index must stay in
    // range (the sanitizer build checks the reads).
    for (auto [y, x] : {std::pair<double, double>{NAN, 1.0}, {1.0, INFINITY}, {INFINITY, INFINITY}, {NAN, NAN}})
        sink = texbake::trig::atan2Fast(y, x);
    CHECK(worst <= 3);  // largest at t just above ⅛, where the result is just below ⅛
    for (auto [y, x] : {std::pair<double, double>{INFINITY, 1.0}, {1.0, -INFINITY}, {INFINITY, INFINITY},
                        {NAN, 1.0}, {1.0, NAN}})
        CHECK(sameBits(texbake::trig::atan2D(y, x), std::atan2(y, x)));
}

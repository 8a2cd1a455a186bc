#pragma once
// sin, cos and atan2 in double written out as polynomials, so that a loop
// calling them vectorises (libm's are calls, one lane at a time) and every
// instruction set computes the same bits (plain IEEE operations, no
// contraction: the kernels are built with -ffp-contract=off).
//
// - sin and cos: x = k·π/2 + r, |r| ≤ π/4, with π/2 in three parts (33, 33
//   and 53 significant bits, so k·P1 and k·P2 are exact for |k| < 2²⁰), then
//   the Taylor series of sin r to r¹⁷ and of cos r to r¹⁸ (the first terms
//   left out are below 1e-19 of the result), the quadrant choosing which and
//   its sign.
// - atan2: t = min(|x|, |y|)/max(|x|, |y|) in [0, 1], c the nearest of 0,
//   ¼, ½, ¾, 1 and atan t = atan c + atan((t − c)/(1 + t·c)), whose argument
//   is at most ⅛ (the Taylor series to t¹⁹); then the octant: π/2 − a, π − a
//   or π/2 + a, each atan c and its complements stored as a pair of doubles
//   (high part, rounding error) computed to 80 digits.
//
// Both are within 2.2 units in the last place of the true value (libm's are
// within 1; test_trig.cpp against long double over 1.3 million arguments),
// plenty for positions on a surface; what
// they do not cover they hand to libm: |x| > kTrigReduceLimit for sin and
// cos, a non-finite argument for either (the *Fast forms leave those lanes
// to the caller; sinD, cosD and atan2D check and call libm).

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace texbake::trig {

// Internal linkage in every file that includes this (the per-ISA loops
// among them): a copy the compiler does not inline stays that file's own,
// so a function built with AVX-512 flags can never be linked in for a
// caller in the baseline build (test: check_isa_objects.sh).
namespace {

/// sin and cos reduce exactly up to here (|k| < 2²⁰).
constexpr double kTrigReduceLimit = 1e6;

namespace detail {
constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;
constexpr double kP1 = 0x1.921fb54400000p+0, kP2 = 0x1.0b4611a600000p-34, kP3 = 0x1.3198a2e037073p-69;
constexpr double kRound = 0x1.8p52;  ///< adding and subtracting it rounds to the nearest integer

/// c[0] + z·(c[1] + z·(c[2] + …)), from the innermost term out.
template <size_t N>
inline double horner(double z, const double (&c)[N]) {
    double p = c[N - 1];
    for (size_t k = N - 1; k-- > 0;) p = c[k] + z * p;
    return p;
}

/// sin r = r + r·z·(−1/3! + z/5! − … + z⁷/17!) and cos r = 1 − (z/2 +
/// z²·(−1/4! + z/6! − … + z⁷/18!)), z = r²: the coefficients from the inside
/// of each parenthesis out.
constexpr double kSinTerms[] = {-1.0 / 6.0,          1.0 / 120.0,           -1.0 / 5040.0,
                                1.0 / 362880.0,      -1.0 / 39916800.0,     1.0 / 6227020800.0,
                                -1.0 / 1307674368000.0, 1.0 / 355687428096000.0};
constexpr double kCosTerms[] = {-1.0 / 24.0,         1.0 / 720.0,              -1.0 / 40320.0,
                                1.0 / 3628800.0,     -1.0 / 479001600.0,       1.0 / 87178291200.0,
                                -1.0 / 20922789888000.0, 1.0 / 6402373705728000.0};
/// atan u = u + u·z·(−1/3 + z/5 − z²/7 + … − z⁸/19), z = u².
constexpr double kAtanTerms[] = {-1.0 / 3, 1.0 / 5, -1.0 / 7, 1.0 / 9, -1.0 / 11, 1.0 / 13, -1.0 / 15, 1.0 / 17, -1.0 / 19};

/// sin r and cos r for |r| ≤ π/4 (a little more is harmless).
inline void sinCosReduced(double r, double& s, double& c) {
    const double z = r * r;
    s = r + (r * z) * horner(z, kSinTerms);
    s = r == 0 ? r : s;  // sin ±0 = ±0 (the sum above is +0 for both)
    c = 1.0 - (0.5 * z + (z * z) * horner(z, kCosTerms));
}

/// x − k·π/2 and k mod 4, for |x| ≤ kTrigReduceLimit.
inline double reduce(double x, int32_t& quadrant) {
    // A lane the reduction does not cover (huge, NaN: its result is
    // discarded) takes k = 0, so that the conversion stays defined.
    const double k0 = (x * kTwoOverPi + kRound) - kRound, k = std::abs(k0) <= 1073741824.0 ? k0 : 0.0;
    quadrant = int32_t(k) & 3;
    return ((x - k * kP1) - k * kP2) - k * kP3;
}

/// atan c (family 0), π/2 − atan c (1), π − atan c (2), π/2 + atan c (3),
/// c = 0, ¼, ½, ¾, 1: high parts and their rounding errors.
constexpr double kAtanHi[4][5] = {
    {0.0, 0x1.f5b75f92c80ddp-3, 0x1.dac670561bb4fp-2, 0x1.4978fa3269ee1p-1, 0x1.921fb54442d18p-1},
    {0x1.921fb54442d18p+0, 0x1.5368c951e9cfdp+0, 0x1.1b6e192ebbe44p+0, 0x1.dac670561bb4fp-1, 0x1.921fb54442d18p-1},
    {0x1.921fb54442d18p+1, 0x1.72c43f4b1650ap+1, 0x1.56c6e7397f5aep+1, 0x1.3fc176b7a8560p+1, 0x1.2d97c7f3321d2p+1},
    {0x1.921fb54442d18p+0, 0x1.d0d6a1369bd34p+0, 0x1.0468a8ace4df6p+1, 0x1.1b6e192ebbe44p+1, 0x1.2d97c7f3321d2p+1}};
constexpr double kAtanLo[4][5] = {
    {0.0, 0x1.8ab6e3cf7afbdp-57, 0x1.a2b7f222f65e2p-56, 0x1.2419a87f2a458p-56, 0x1.1a62633145c07p-55},
    {0x1.1a62633145c07p-54, -0x1.96f47948a99f1p-54, 0x1.b1b466a88828ep-54, 0x1.a2b7f222f65e2p-55,
     0x1.1a62633145c07p-55},
    {0x1.1a62633145c07p-53, 0x1.c1b6f4f44e10bp-53, 0x1.660b64ece6f4bp-53, -0x1.441a3bd3f1083p-58,
     0x1.a79394c9e8a0ap-54},
    {0x1.1a62633145c07p-54, -0x1.a23602a65700cp-57, 0x1.0620bf7406affp-55, 0x1.b1b466a88828ep-53,
     0x1.a79394c9e8a0ap-54}};
}  // namespace detail

/// sin x and cos x for finite |x| ≤ kTrigReduceLimit (anything else: some
/// value, with no undefined behaviour, for a loop's lanes it discards).
inline void sinCosFast(double x, double& s, double& c) {
    int32_t q;
    const double r = detail::reduce(x, q);
    double sr, cr;
    detail::sinCosReduced(r, sr, cr);
    // Quadrant q: sin x = sin r, cos r, −sin r, −cos r; cos x = cos r, −sin r, −cos r, sin r.
    const double a = (q & 1) ? cr : sr, b = (q & 1) ? sr : cr;
    s = (q & 2) ? -a : a;
    c = ((q + 1) & 2) ? -b : b;
}
inline double sinFast(double x) {
    double s, c;
    sinCosFast(x, s, c);
    return s;
}
/// True where sinCosFast covers x (false for NaN and ±inf too).
inline bool sinCosCovers(double x) { return std::abs(x) <= kTrigReduceLimit; }

/// atan2(y, x) for finite x and y, with atan2's signs of zero and its
/// results at ±0: atan2(±0, +0) = ±0, atan2(±0, −0) = ±π (anything else: a
/// value, not a fault).
inline double atan2Fast(double y, double x) {
    const double ax = std::abs(x), ay = std::abs(y);
    const bool swap = ay > ax;
    const double hi = swap ? ay : ax, lo = swap ? ax : ay;
    // In [0, 1]; 0 for 0/0, and for the NaN a non-finite argument gives, so
    // that the table index below stays in range on every lane.
    const double q = lo / hi, t = q >= 0 && q <= 1 ? q : 0.0;
    const int32_t idx = int32_t(t * 4 + 0.5);  // the nearest quarter, 0..4
    const double cq = idx * 0.25;
    const double u = (t - cq) / (1.0 + t * cq);  // |u| ≤ ⅛
    const double z = u * u;
    const double at = u + (u * z) * detail::horner(z, detail::kAtanTerms);  // atan u
    const int family = (std::signbit(x) ? 2 : 0) + (swap ? 1 : 0);
    // Families 1 and 2 subtract atan u, 0 and 3 add it.
    const double sgn = (family == 1 || family == 2) ? -1.0 : 1.0;
    const double r = detail::kAtanHi[family][idx] + (detail::kAtanLo[family][idx] + sgn * at);
    return std::copysign(r, y);
}

/// The checked forms: libm beyond what the polynomials cover.
inline void sinCosD(double x, double& s, double& c) {
    if (sinCosCovers(x)) {
        sinCosFast(x, s, c);
    } else {
        s = std::sin(x);
        c = std::cos(x);
    }
}
inline double sinD(double x) { return sinCosCovers(x) ? sinFast(x) : std::sin(x); }
inline double cosD(double x) {
    double s, c;
    sinCosD(x, s, c);
    return c;
}
inline double atan2D(double y, double x) {
    return std::isfinite(x) && std::isfinite(y) ? atan2Fast(y, x) : std::atan2(y, x);
}
/// acos c for c in [−1, 1], as atan2(√((1 − c)(1 + c)), c) (exact products
/// near ±1, where 1 − c² would cancel).
inline double acosFast(double c) { return atan2Fast(std::sqrt((1 - c) * (1 + c)), c); }

}  // namespace

}  // namespace texbake::trig

#pragma once
// The supersampling's Gaussian weights: e^x for x in [−1, 0], inline so
// that the sub-sampling kernels of every instruction set vectorise it.

namespace texbake {

// Internal linkage in every file that includes this (the per-ISA loops
// among them): a copy the compiler does not inline stays that file's own,
// so a function built with AVX-512 flags can never be linked in for a
// caller in the baseline build (test: check_isa_objects.sh).
namespace {

// e^x for x in [−1, 0] (a sub-sample's Gaussian weight, x = −2r² with r
// at most √½ from the pixel's centre): the Taylor series about −½ to degree
// 13 in double, within 1e-15 of e^x, so the float it rounds to is e^x
// correctly rounded in all but ~1e-8 of cases. A chain of multiplies and
// adds, so the weights' loop vectorises and gives the same bits on every
// machine and C library (libm's expf, a call per weight, was a seventh of a
// 4 × 4 supersampled bake; it is within 0.502 ulp, so it differs from this
// in the last bit for a few weights in a thousand).
inline float gaussianExp(float x) {
    constexpr double kInvFactorial[14] = {1.0,
                                          1.0,
                                          1.0 / 2,
                                          1.0 / 6,
                                          1.0 / 24,
                                          1.0 / 120,
                                          1.0 / 720,
                                          1.0 / 5040,
                                          1.0 / 40320,
                                          1.0 / 362880,
                                          1.0 / 3628800,
                                          1.0 / 39916800,
                                          1.0 / 479001600,
                                          1.0 / 6227020800.0};
    constexpr double kExpMinusHalf = 0.60653065971263342360;  // e^−½
    const double y = double(x) + 0.5;
    double p = kInvFactorial[13];
    for (int k = 12; k >= 0; --k) p = p * y + kInvFactorial[k];
    return float(p * kExpMinusHalf);
}

}  // namespace

}  // namespace texbake

#pragma once
// Finite tests and narrowing written so that loops over them vectorise.

#include <cmath>

namespace texbake {
// Internal linkage, so that a per-ISA object's copy (mappings/affine.inc,
// geometry/camera.inc, noise/kernels.inc) is never linked in place of the
// baseline's.
namespace {

/// std::isfinite(x) as a comparison (|x| ≤ the largest double: false for
/// ±∞ and NaN), which vectorises.
inline bool finiteD(double x) { return std::abs(x) <= 1.7976931348623157e308; }

/// float(x), or 0 where x is not finite or beyond float's range (found by the
/// fuzzer: a camera 1e103 away made a texture coordinate infinite).
inline float finiteOr0(double x) {
    float f = float(x);
    return std::abs(f) <= 3.40282347e38f ? f : 0.0f;  // = isfinite(f), written so loops vectorise
}

}  // namespace
}  // namespace texbake

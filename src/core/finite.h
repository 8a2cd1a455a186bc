#pragma once
// Finite tests and narrowing written so that loops over them vectorise.

#include <algorithm>
#include <cmath>

namespace texbake {
// Internal linkage, so that a per-ISA object's copy (mappings/mapping_kernels.inc,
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

constexpr double kFloatMax = 3.4028234663852886e38;  ///< float's largest finite value

/// v as a float, saturated at ±float's largest (v not NaN): where texbake's
/// arithmetic leaves float's range, a value saturates rather than becoming
/// ±∞ (and later NaN), as an integer output saturates at its ends.
inline float saturateToFloat(double v) { return float(std::min(std::max(v, -kFloatMax), kFloatMax)); }

/// Whether a float is finite, written as a comparison so that loops vectorise.
inline bool finiteF(float x) { return std::abs(x) <= 3.40282347e38f; }

}  // namespace
}  // namespace texbake

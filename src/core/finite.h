#pragma once
// Narrowing a double to float, finite or 0.

#include <cmath>

namespace texbake {
// Internal linkage, so that a per-ISA object's copy (mappings/affine.inc) is
// never linked in place of the baseline's.
namespace {

/// float(x), or 0 where x is not finite or beyond float's range (found by the
/// fuzzer: a camera 1e103 away made a texture coordinate infinite).
inline float finiteOr0(double x) {
    float f = float(x);
    return std::abs(f) <= 3.40282347e38f ? f : 0.0f;  // = isfinite(f), written so loops vectorise
}

}  // namespace
}  // namespace texbake

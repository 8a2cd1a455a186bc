#pragma once
// The angle mappings' shared pieces (spherical and cylindrical): the
// constants, an angle's derivative and its clamp to one period. Used by
// their per-ISA loops (mapping_kernels.inc) and by the one-sample path of
// mappings.cpp, so both compute the same. Internal linkage, so a per-ISA
// object's copy is never linked in place of the baseline's.

#include <cmath>

#include "core/finite.h"

namespace texbake {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInvPi = 1 / kPi, kInv2Pi = 1 / (2 * kPi);

/// d(atan2(y, x)) / (2π) for the step (dx, dy), ρ² = x² + y²: the angle's
/// analytic derivative, continuous across the ±π seam; not finite on the axis.
inline double dAngle(double x, double y, double rho2, double dx, double dy) {
    return rho2 > 0 ? (x * dy - y * dx) / rho2 * kInv2Pi : HUGE_VAL;
}

/// A footprint wider than a whole period of the angle covers all of it: the
/// angle derivatives are clamped to one period. That is also the finite value
/// at the poles and on the axis, where the angle is undefined (selects, so
/// that loops over it vectorise).
inline float clampPeriod(double d) {
    const double c = d < -1.0 ? -1.0 : (1.0 < d ? 1.0 : d);
    return finiteD(d) ? float(c) : 1.0f;
}

}  // namespace
}  // namespace texbake

#pragma once
// The share of a pixel's box on one side of a straight edge: used by the
// dots' closed form (each dot's edge across the footprint) and by the
// camera (the plane's horizon across a pixel); and two values blended in
// given shares (the patterns' weights, a pixel the horizon crosses).

#include <cmath>

namespace texbake {
// Internal linkage, so that a per-ISA object's copy (cells.inc, camera.inc)
// is never linked in place of the baseline's.
namespace {

/// The share of a box on the inside of a straight edge at signed distance d
/// (inside > 0) from its centre, when the box spans widths p and q along the
/// edge's normal (a parallelogram's two edges projected on it): the
/// distribution of the sum of two uniform variables of those widths, a
/// trapezoid, up to d. Exact for a straight edge.
/// Written as selects (every case computed, one kept), so that a loop over
/// it vectorises (the dots' edges, cells.inc).
inline double halfPlaneCoverage(double d, double p, double q) {
    const double hi = p < q ? q : p, lo = p < q ? p : q;
    const double a1 = 0.5 * (hi - lo), a2 = 0.5 * (hi + lo);
    const double ramp = 0.5 + d / hi;  // the trapezoid's straight part, |d| ≤ a1
    const double tail = (d > 0 ? (a2 - d) * (a2 - d) : (d + a2) * (d + a2)) / (2 * hi * lo);
    const double curve = d > 0 ? 1 - tail : tail;  // its quadratic ends
    const double inside = d > 0 ? 1.0 : 0.0;
    return !(hi > 1e-12) ? inside : d >= a2 ? 1.0 : d <= -a2 ? 0.0 : std::abs(d) <= a1 ? ramp : curve;
}

/// a and b in the shares 1 − w and w, exactly a at w ≤ 0 and exactly b at
/// w ≥ 1, so an infinite value in the unselected one never turns into
/// 0·∞ = NaN.
inline float blend(float a, float b, float w) { return w <= 0 ? a : w >= 1 ? b : (1 - w) * a + w * b; }

}  // namespace
}  // namespace texbake

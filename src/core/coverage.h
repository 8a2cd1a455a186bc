#pragma once
// The share of a pixel's box on one side of a straight edge: used by the
// dots' closed form (each dot's edge across the footprint) and by the
// camera (the plane's horizon across a pixel); and two values blended in
// given shares (the patterns' weights, a pixel the horizon crosses).

#include <cmath>
#include <utility>

namespace texbake {

/// The share of a box on the inside of a straight edge at signed distance d
/// (inside > 0) from its centre, when the box spans widths p and q along the
/// edge's normal (a parallelogram's two edges projected on it): the
/// distribution of the sum of two uniform variables of those widths, a
/// trapezoid, up to d. Exact for a straight edge.
inline double halfPlaneCoverage(double d, double p, double q) {
    if (p < q) std::swap(p, q);
    if (!(p > 1e-12)) return d > 0 ? 1 : 0;
    const double a1 = 0.5 * (p - q), a2 = 0.5 * (p + q);
    if (d >= a2) return 1;
    if (d <= -a2) return 0;
    if (std::abs(d) <= a1) return 0.5 + d / p;
    return d > 0 ? 1 - (a2 - d) * (a2 - d) / (2 * p * q) : (d + a2) * (d + a2) / (2 * p * q);
}

/// a and b in the shares 1 − w and w, exactly a at w ≤ 0 and exactly b at
/// w ≥ 1, so an infinite value in the unselected one never turns into
/// 0·∞ = NaN.
inline float blend(float a, float b, float w) { return w <= 0 ? a : w >= 1 ? b : (1 - w) * a + w * b; }

}  // namespace texbake

#pragma once
// The resolution of a texture coordinate. A float s (a 2D mapping's) or a
// double point (a solid mapping's) is known only to within the spacing of
// its numbers there: 2⁻²³·|s| for a float, so one cell from |s| = 2²³
// (8.4 million) on, two from 2²⁴; 2⁻⁵²·|p| for a double. The filtering paths
// (closed forms, EWA, trilinear) take a footprint at least that wide, so
// that far out a pattern fades into its mean over the magnitudes where the
// numbers stop resolving it, instead of showing whichever cell every
// coordinate rounds to (docs/format.md, numerical behaviour).

#include <algorithm>
#include <cmath>

#include "core/sample_batch.h"

namespace texbake {
// Internal linkage, as core/finite.h.
namespace {

/// The gap from x to the next float (double) away from 0.
inline double spacingOf(float x) {
    const float a = std::abs(x);
    return double(std::nextafter(a, HUGE_VALF)) - double(a);
}
inline double spacingOf(double x) {
    const double a = std::abs(x);
    return std::nextafter(a, HUGE_VAL) - a;
}

/// One axis of a footprint — its changes dx, dy one pixel over — made at
/// least ±g wide: a half-width (|dx| + |dy|)/2 narrower than g is stretched
/// to g. A zero one is left: the coordinate does not move across the pixel
/// (a zero scale, the plane's z), so it is as exact as the number the graph
/// gave, and a point on a cell's edge keeps its cell (a stretch there would
/// turn a whole checkerboard grey). g is capped at 10³⁰ (a footprint that
/// wide is fully minified for every pattern).
template <typename T>
inline void footprintAtLeast(T& dx, T& dy, double g) {
    g = std::min(g, 1e30);
    const double e = 0.5 * (std::abs(double(dx)) + std::abs(double(dy)));
    if (!(e < g) || e == 0) return;
    const double k = g / e;
    dx = T(double(dx) * k);
    dy = T(double(dy) * k);
}

/// Every sample's 2D footprint at least the spacing of its (s, t).
inline void footprintsAtLeastSpacing(TexCoord2D& tc, size_t n) {
    for (size_t i = 0; i < n; ++i) {
        footprintAtLeast(tc.dsdx[i], tc.dsdy[i], spacingOf(tc.s[i]));
        footprintAtLeast(tc.dtdx[i], tc.dtdy[i], spacingOf(tc.t[i]));
    }
}

/// Every sample's 3D footprint at least the spacing of its point.
inline void footprintsAtLeastSpacing(TexCoord3D& tc, size_t n) {
    for (size_t i = 0; i < n; ++i) {
        footprintAtLeast(tc.dpdx.x[i], tc.dpdy.x[i], spacingOf(tc.p.x[i]));
        footprintAtLeast(tc.dpdx.y[i], tc.dpdy.y[i], spacingOf(tc.p.y[i]));
        footprintAtLeast(tc.dpdx.z[i], tc.dpdy.z[i], spacingOf(tc.p.z[i]));
    }
}

}  // namespace
}  // namespace texbake

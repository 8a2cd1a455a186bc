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
#include <cstdint>
#include <cstring>

#include "core/sample_batch.h"

namespace texbake {
// Internal linkage, as core/finite.h.
namespace {

/// The gap from x to the next float (double) away from 0: 2^(e − 23)
/// (2^(e − 52)) for x's exponent e, from the bits, so that the loops over a
/// batch vectorise (std::nextafter is a call per value; its cost is in
/// docs/performance.md, "Choices measured in the code"). 0 for zero and denormals (their footprints are not
/// stretched); at float's largest 2¹⁰⁴, past footprintAtLeast's cap.
inline double spacingOf(float x) {
    uint32_t u;
    std::memcpy(&u, &x, 4);
    u &= 0x7F800000u;  // 2^e, as a float
    float p;
    std::memcpy(&p, &u, 4);
    return double(p) * 0x1p-23;
}
inline double spacingOf(double x) {
    uint64_t u;
    std::memcpy(&u, &x, 8);
    u &= 0x7FF0000000000000ull;
    double p;
    std::memcpy(&p, &u, 8);
    return p * 0x1p-52;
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

/// Whether footprintAtLeast would stretch this axis (the same test), as a
/// select: a batch is scanned for it first, in a loop that vectorises, and
/// stretched only where some sample needs it (almost never: far out only).
template <typename T>
inline bool needsStretch(T dx, T dy, double g) {
    g = std::min(g, 1e30);
    const double e = 0.5 * (std::abs(double(dx)) + std::abs(double(dy)));
    return (e < g) && (e != 0);
}

/// A float's spacing in float (0 where it underflows: below 2⁻¹⁰³, never a
/// footprint to stretch), for the scan: 8 or 16 lanes where double has 4.
inline float spacingF(float x) {
    uint32_t u;
    std::memcpy(&u, &x, 4);
    u &= 0x7F800000u;
    float p;
    std::memcpy(&p, &u, 4);
    return p * 0x1p-23f;
}

/// Every sample's 2D footprint at least the spacing of its (s, t).
inline void footprintsAtLeastSpacing(TexCoord2D& tc, size_t n) {
    // The scan in float, conservatively wide (a 1% margin on the spacing, so
    // float rounding of the half-width never hides a footprint needsStretch
    // would stretch); the stretch below decides exactly, in double.
    int any = 0;
    for (size_t i = 0; i < n; ++i) {
        const float es = 0.5f * (std::abs(tc.dsdx[i]) + std::abs(tc.dsdy[i]));
        const float et = 0.5f * (std::abs(tc.dtdx[i]) + std::abs(tc.dtdy[i]));
        any |= int(es < 1.01f * spacingF(tc.s[i])) | int(et < 1.01f * spacingF(tc.t[i]));
    }
    if (!any) return;
    for (size_t i = 0; i < n; ++i) {
        footprintAtLeast(tc.dsdx[i], tc.dsdy[i], spacingOf(tc.s[i]));
        footprintAtLeast(tc.dtdx[i], tc.dtdy[i], spacingOf(tc.t[i]));
    }
}

/// Every sample's 3D footprint at least the spacing of its point.
inline void footprintsAtLeastSpacing(TexCoord3D& tc, size_t n) {
    int any = 0;
    for (size_t i = 0; i < n; ++i)
        any |= int(needsStretch(tc.dpdx.x[i], tc.dpdy.x[i], spacingOf(tc.p.x[i]))) |
               int(needsStretch(tc.dpdx.y[i], tc.dpdy.y[i], spacingOf(tc.p.y[i]))) |
               int(needsStretch(tc.dpdx.z[i], tc.dpdy.z[i], spacingOf(tc.p.z[i])));
    if (!any) return;
    for (size_t i = 0; i < n; ++i) {
        footprintAtLeast(tc.dpdx.x[i], tc.dpdy.x[i], spacingOf(tc.p.x[i]));
        footprintAtLeast(tc.dpdx.y[i], tc.dpdy.y[i], spacingOf(tc.p.y[i]));
        footprintAtLeast(tc.dpdx.z[i], tc.dpdy.z[i], spacingOf(tc.p.z[i]));
    }
}

}  // namespace
}  // namespace texbake

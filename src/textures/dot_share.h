#pragma once
// One polka dot's share of a footprint piece (the dots' closed form, Dots in
// dots.cpp): shared by its per-piece search and the per-ISA loop
// over a batch's dotted cells (cells.inc). Internal linkage, so a per-ISA
// object's copy is never linked in place of the baseline's
// (tests/check_isa_objects.sh).

#include <cmath>

#include "core/coverage.h"

namespace texbake {
namespace {

constexpr double kDotRadius = .35;  ///< pbrt's dots' radius, in cells

/// Where a dot centred at (cs, ct) stands against the parallelogram centred
/// at (s, t) and spanned by (sx, tx), (sy, ty): kOutside or kInside where
/// dotEdgeShare would give exactly 0 or 1 — the edge lies beyond the box's
/// reach along the radius, or inside it even after dotEdgeShare's
/// tangential shift (e bounds that reach: each projection |n·∂| ≤ |∂s| +
/// |∂t|; the margins of 10⁻⁹ cover the rounding) — else kEdge.
/// Non-short-circuit logic, so that a loop over it has no branch.
enum DotSide { kOutside = 0, kInside = 1, kEdge = 2 };
inline int dotSide(double s, double t, double sx, double sy, double tx, double ty, double cs, double ct) {
    const double r = kDotRadius;
    const double vs = s - cs, vt = t - ct, rho2 = vs * vs + vt * vt;
    const double ex = std::abs(sx) + std::abs(tx), ey = std::abs(sy) + std::abs(ty), e = 0.5 * (ex + ey);
    const bool outside = rho2 > (r + e) * (r + e) * (1 + 1e-9);
    const bool inside = (e < 0.5 * r) & (rho2 + (ex * ex + ey * ey) / 12 <= (r - e) * (r - e) * (1 - 1e-9));
    return int(inside) + 2 * int(!outside & !inside);
}

/// The share of that parallelogram the dot covers: the box filter of its
/// edge taken as straight there (the trapezoid of halfPlaneCoverage, exact
/// for a straight edge), nearly exact while the parallelogram is small
/// against a dot.
inline double dotEdgeShare(double s, double t, double sx, double sy, double tx, double ty, double cs, double ct) {
    const double vs = s - cs, vt = t - ct, rho = std::sqrt(vs * vs + vt * vt);
    const double ns = rho > 0 ? vs / rho : 1, nt = rho > 0 ? vt / rho : 0;
    // The pixel's box seen along the radius: the sum of two uniform steps of
    // widths |n·∂/∂x| and |n·∂/∂y|. The circle bends away along the tangent
    // m: a point moved by τ along it is √(ρ² + τ²) from the centre; the
    // box's tangential spread (τ² averaged: (|m·∂/∂x|² + |m·∂/∂y|²)/12)
    // moves the edge by that much.
    const double ms = -nt, mt = ns;
    const double mx = ms * sx + mt * tx, my = ms * sy + mt * ty;
    const double tau2 = (mx * mx + my * my) / 12;
    return halfPlaneCoverage(kDotRadius - std::sqrt(rho * rho + tau2), std::abs(ns * sx + nt * tx),
                             std::abs(ns * sy + nt * ty));
}

/// The dot's share: dotSide's 0 or 1 where it decides, else dotEdgeShare
/// (both computed, one kept, so that a loop over it vectorises).
inline double dotShare(double s, double t, double sx, double sy, double tx, double ty, double cs, double ct) {
    const int side = dotSide(s, t, sx, sy, tx, ty, cs, ct);
    const double edge = dotEdgeShare(s, t, sx, sy, tx, ty, cs, ct);
    return side == kEdge ? edge : double(side);
}

}  // namespace
}  // namespace texbake

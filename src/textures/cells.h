#pragma once
// The cell loops of the checkerboards and the dots (textures/checkerboard.cpp, dots.cpp):
// which footprints lie inside one cell, which cells of a footprint hold a
// dot and each dot's share, built once per instruction set like the
// sub-sampling loops (src/textures/cells.inc) and chosen with them. Integer
// comparisons, and the same operations as the scalar formulas (selects for
// branches), so every build gives the same answers.

#include <cstddef>
#include <cstdint>

#include "core/isa_family.h"

namespace texbake {

struct CellKernels {
    const char* isa;
    /// Where a footprint's box (half-widths (|∂/∂x| + |∂/∂y|)/2 on each
    /// axis) lies inside one cell of the unit grid: w[i] = that cell's parity
    /// (⌊s⌋ + ⌊t⌋ odd) and general[i] = 0; general[i] = 1 elsewhere (w[i]
    /// then unspecified) and for coordinates beyond ±2³⁰ or not finite. The
    /// box in double, as the general code computes it.
    void (*inside2D)(const float* s, const float* t, const float* dsdx, const float* dsdy, const float* dtdx,
                     const float* dtdy, size_t n, float* w, unsigned char* general);
    /// The same over a solid grid: (x, y, z) and the two differentials' components.
    void (*inside3D)(const double* const p[3], const float* const dpdx[3], const float* const dpdy[3], size_t n,
                     float* w, unsigned char* general);
    /// The dots' cells (Dots in dots.cpp; a dot's cell is centred on
    /// the integers, so the box shifted by ½ is floored): for the
    /// parallelogram of centre (s, t) and axes (sx, tx), (sy, ty), the
    /// lowest cell (r0, c0) its box touches, and
    ///  - whole = 0 where the box spans at most two cells on each axis: keep's
    ///    bits 0–3 say which of the cells (r0, c0), (r0 + 1, c0), (r0, c0 + 1),
    ///    (r0 + 1, c0 + 1) it touches and `dotted` marks, bit j·ps + i for the
    ///    cell at place (i, j) of the ps × pt period (ps, pt ≤ 256);
    ///  - whole = 2 where it spans three on an axis (and at most three on
    ///    both): keep = (r1 − r0) | (c1 − c0) << 2, r1, c1 its highest cells;
    ///  - whole = 1 where it spans more or reaches beyond ±2³⁰ (keep 0).
    void (*dotCells)(const double* s, const double* t, const double* sx, const double* sy, const double* tx,
                     const double* ty, size_t n, const uint32_t* dotted, int32_t ps, int32_t pt, int32_t* r0,
                     int32_t* c0, unsigned char* keep, unsigned char* whole);
    /// share[i] = dotShare (textures/dot_share.h) of the dot centred at
    /// (cs[i], ct[i]) over piece[i]'s parallelogram (s, t, sx, sy, tx, ty
    /// indexed by piece).
    void (*dotShares)(const double* s, const double* t, const double* sx, const double* sy, const double* tx,
                      const double* ty, const uint32_t* piece, const double* cs, const double* ct, size_t n,
                      double* share);
};

/// The kernels of the best build the chosen level runs (core/isa.h).
const CellKernels& cellKernels();
/// Kernels of one instruction set; null when this build or CPU lacks it.
const CellKernels* cellKernelsFor(const char* isa);

TEXBAKE_PER_ISA_TABLES(CellKernels, kCellKernels)

}  // namespace texbake

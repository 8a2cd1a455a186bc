// The checkerboards' inside-one-cell loops and the dots' cell and share loops
// (textures/cells.h), built once per instruction set (texbake_isa_family in
// CMakeLists.txt; flags from cmake/texbakeIsa.cmake). Plain loops the
// compiler vectorises for the build's instruction set; no library calls and
// nothing that is not inlined, so no function of another build's flags can
// stand in for them.

#include <cmath>
#include <cstdint>

#include "textures/cell_span.h"
#include "textures/cells.h"
#include "textures/dot_share.h"

namespace texbake {
namespace TEXBAKE_KERNEL_NS {
namespace {

// Most footprints are inside one cell (every pixel of a 2048² bake but the
// farthest; 85% at 256 × 192 on a plane to the horizon): there the pattern
// is constant over the footprint's box, so the exact mean is the cell's
// parity, and only the rest need the general code.

void inside2D(const float* __restrict s, const float* __restrict t, const float* __restrict dsdx,
              const float* __restrict dsdy, const float* __restrict dtdx, const float* __restrict dtdy, size_t n,
              float* __restrict w, unsigned char* __restrict general) {
    for (size_t i = 0; i < n; ++i) {
        const CellSpan a = cellSpan(s[i], dsdx[i], dsdy[i]), c = cellSpan(t[i], dtdx[i], dtdy[i]);
        const bool ok = inCellRange(a) && inCellRange(c);
        const int32_t a0 = floorIf(a.lo, ok), a1 = floorIf(a.hi, ok), c0 = floorIf(c.lo, ok), c1 = floorIf(c.hi, ok);
        general[i] = !ok || ((a0 ^ a1) | (c0 ^ c1)) != 0;
        w[i] = float((a0 ^ c0) & 1);
    }
}

void inside3D(const double* const p[3], const float* const dpdx[3], const float* const dpdy[3], size_t n, float* w,
              unsigned char* general) {
    const double *__restrict x = p[0], *__restrict y = p[1], *__restrict z = p[2];
    const float *__restrict xx = dpdx[0], *__restrict xy = dpdx[1], *__restrict xz = dpdx[2];
    const float *__restrict yx = dpdy[0], *__restrict yy = dpdy[1], *__restrict yz = dpdy[2];
    float* __restrict out = w;
    unsigned char* __restrict flag = general;
    // (the cost model declines this loop; vectorised it measured faster)
#pragma clang loop vectorize(enable)
    for (size_t i = 0; i < n; ++i) {
        const CellSpan a = cellSpan(x[i], xx[i], yx[i]), b = cellSpan(y[i], xy[i], yy[i]);
        const CellSpan c = cellSpan(z[i], xz[i], yz[i]);
        const bool ok = inCellRange(a) && inCellRange(b) && inCellRange(c);
        const int32_t a0 = floorIf(a.lo, ok), a1 = floorIf(a.hi, ok), b0 = floorIf(b.lo, ok), b1 = floorIf(b.hi, ok);
        const int32_t c0 = floorIf(c.lo, ok), c1 = floorIf(c.hi, ok);
        flag[i] = !ok || ((a0 ^ a1) | (b0 ^ b1) | (c0 ^ c1)) != 0;
        out[i] = float((a0 ^ b0 ^ c0) & 1);
    }
}

// The dots' closed form asks, for each piece of a footprint, which of the
// up to 2 × 2 cells its box touches hold a dot: a table lookup per cell,
// whose answer mispredicted as a branch about as often as not. Here it is
// a bit mask, computed without branches. Mask: the period is the lattice's
// own 256 × 256 (periodPlace's mask, not a division).
template <bool Mask>
void dotCellsLoop(const double* __restrict s, const double* __restrict t, const double* __restrict sx,
                  const double* __restrict sy, const double* __restrict tx, const double* __restrict ty, size_t n,
                  const uint32_t* __restrict dotted, int32_t ps, int32_t pt, int32_t* __restrict r0out,
                  int32_t* __restrict c0out, unsigned char* __restrict keep, unsigned char* __restrict whole) {
    if (Mask) ps = pt = 256;
    for (size_t i = 0; i < n; ++i) {
        const CellSpan a0 = cellSpan(s[i], sx[i], sy[i]), b0 = cellSpan(t[i], tx[i], ty[i]);
        const CellSpan a = {a0.lo + .5, a0.hi + .5}, b = {b0.lo + .5, b0.hi + .5};
        const bool ok = inCellRange(a) && inCellRange(b);
        const int32_t r0 = floorIf(a.lo, ok), r1 = floorIf(a.hi, ok), c0 = floorIf(b.lo, ok), c1 = floorIf(b.hi, ok);
        const int32_t sr = r1 - r0, sc = c1 - c0;  // 0, 1 or 2 more cells on each axis
        const int32_t far = int32_t(!ok) | int32_t(sr > 2) | int32_t(sc > 2), three = int32_t(sr > 1) | int32_t(sc > 1);
        const int32_t i0 = periodPlace(r0, ps), j0 = periodPlace(c0, pt);
        const int32_t i1 = nextPlace(i0, ps), j1 = nextPlace(j0, pt);
        const int32_t k00 = j0 * ps + i0, k01 = j0 * ps + i1, k10 = j1 * ps + i0, k11 = j1 * ps + i1;
        const int32_t wr = int32_t(sr > 0), wc = int32_t(sc > 0);
        const int32_t m = tableBit(dotted, k00) | (tableBit(dotted, k01) & wr) << 1 |
                          (tableBit(dotted, k10) & wc) << 2 | (tableBit(dotted, k11) & wr & wc) << 3;
        r0out[i] = r0;
        c0out[i] = c0;
        whole[i] = (unsigned char)(far ? 1 : three ? 2 : 0);
        keep[i] = (unsigned char)(far ? 0 : three ? sr | sc << 2 : m);
    }
}

void dotCells(const double* s, const double* t, const double* sx, const double* sy, const double* tx,
              const double* ty, size_t n, const uint32_t* dotted, int32_t ps, int32_t pt, int32_t* r0, int32_t* c0,
              unsigned char* keep, unsigned char* whole) {
    if (ps == 256 && pt == 256)
        dotCellsLoop<true>(s, t, sx, sy, tx, ty, n, dotted, ps, pt, r0, c0, keep, whole);
    else
        dotCellsLoop<false>(s, t, sx, sy, tx, ty, n, dotted, ps, pt, r0, c0, keep, whole);
}

// Each dotted cell's share of its piece: the side and the edge's share both
// computed, one kept (as branches they mispredicted), gathers by piece.
void dotShares(const double* __restrict s, const double* __restrict t, const double* __restrict sx,
               const double* __restrict sy, const double* __restrict tx, const double* __restrict ty,
               const uint32_t* __restrict piece, const double* __restrict cs, const double* __restrict ct, size_t n,
               double* __restrict share) {
    // At most 4 lanes: 8 (AVX-512's divisions and square roots on 512-bit
    // registers) made whole bakes slower and unsteady (docs/performance.md,
    // "Choices measured in the code").
#pragma clang loop vectorize_width(4)
    for (size_t i = 0; i < n; ++i) {
        const uint32_t p = piece[i];
        share[i] = dotShare(s[p], t[p], sx[p], sy[p], tx[p], ty[p], cs[i], ct[i]);
    }
}

}  // namespace

extern const CellKernels kCellKernels = {TEXBAKE_KERNEL_ISA, inside2D, inside3D, dotCells, dotShares};

}  // namespace TEXBAKE_KERNEL_NS
}  // namespace texbake

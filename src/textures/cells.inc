// The checkerboards' inside-one-cell loops (textures/cells.h), included by
// cells_<isa>.cpp with TEXBAKE_KERNEL_NS and TEXBAKE_KERNEL_ISA defined
// (flags in CMakeLists.txt). One plain loop the compiler vectorises for the
// build's instruction set; no library calls and nothing that is not
// inlined, so no function of another build's flags can stand in for it.

#include <cmath>
#include <cstdint>

#include "textures/cell_span.h"
#include "textures/cells.h"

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

}  // namespace

extern const CellKernels kCellKernels = {TEXBAKE_KERNEL_ISA, inside2D, inside3D};

}  // namespace TEXBAKE_KERNEL_NS
}  // namespace texbake

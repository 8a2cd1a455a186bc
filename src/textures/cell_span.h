#pragma once
// Whether a footprint's box lies inside one cell of the unit grid, per axis:
// shared by the checkerboards' per-ISA first pass (cells.inc) and the
// stripes' inline test (pattern.h); and a cell's place in a period, shared
// by the dots' per-ISA cell loop and their scalar code (dots.cpp).
// Internal linkage, so a per-ISA object's copy is never linked in place of
// the baseline's (tests/check_isa_objects.sh).

#include <cmath>
#include <cstdint>

namespace texbake {
namespace {

/// One axis of a footprint's box: the coordinate ± (|∂/∂x| + |∂/∂y|)/2, in
/// double as the general code computes it.
struct CellSpan {
    double lo, hi;
};
inline CellSpan cellSpan(double x, double dx, double dy) {
    const double e = 0.5 * (std::abs(dx) + std::abs(dy));
    return {x - e, x + e};
}
/// Within ±2³⁰, so the conversions below are defined (NaN fails too).
inline bool inCellRange(CellSpan a) { return std::abs(a.lo) < 0x1p30 && std::abs(a.hi) < 0x1p30; }
/// ⌊x⌋ where `ok`, 0 elsewhere (without converting an out-of-range value).
inline int32_t floorIf(double x, bool ok) {
    const double y = ok ? x : 0;
    const int32_t k = int32_t(y);
    return k - int32_t(double(k) > y);
}

/// Cell r's place in a period of p cells, in [0, p): its index's low 8 bits
/// when p is 256 (a constant there, so no division), else r mod p.
inline int32_t periodPlace(int32_t r, int32_t p) {
    if (p == 256) return r & 255;
    const int32_t i = r % p;
    return i < 0 ? i + p : i;
}
/// The next cell's place: r + 1's, from r's.
inline int32_t nextPlace(int32_t i, int32_t p) { return i + 1 == p ? 0 : i + 1; }
/// Bit k of a table of 32-bit words.
inline int32_t tableBit(const uint32_t* bits, int32_t k) { return int32_t(bits[k >> 5] >> (k & 31)) & 1; }

}  // namespace
}  // namespace texbake

#pragma once
// Perlin's lattice pieces shared by the scalar noise and the batch kernels.

#include <cmath>
#include <cstdint>

#include "noise/noise.h"

namespace texbake {

inline float fade(float t) { return t * t * t * (t * (t * 6 - 15) + 10); }
inline float lerp(float t, float a, float b) { return a + t * (b - a); }

// Perlin's gradient rule: the 12 cube-edge directions, padded to 16 with
// (1,1,0), (−1,1,0), (0,−1,1), (0,−1,−1).
inline float gradPerlin(int h, float x, float y, float z) {
    h &= 15;
    float u = h < 8 ? x : y;
    float v = h < 4 ? y : (h == 12 || h == 14) ? x : z;
    return ((h & 1) ? -u : u) + ((h & 2) ? -v : v);
}

// pbrt-v3/v4's rule: u = x for h < 8 or h in {12, 13}; v = y for h < 4 or h in
// {12, 13}, else z. Equal to Perlin's except for h = 13 and h = 14.
inline float gradPbrt(int h, float x, float y, float z) {
    h &= 15;
    float u = (h < 8 || h == 12 || h == 13) ? x : y;
    float v = (h < 4 || h == 12 || h == 13) ? y : z;
    return ((h & 1) ? -u : u) + ((h & 2) ? -v : v);
}

/// Splits x into a lattice cell and a fraction in [0, 1), exactly for every
/// finite double: floor and fmod are exact, x − floor(x) is exact. The cell
/// and its neighbour are reduced modulo `period` (0: the table's 256).
inline bool split(double x, int64_t period, int& cell, int& next, float& frac) {
    if (!std::isfinite(x)) return false;
    double fl = std::floor(x);
    double p = period > 0 ? double(period) : 256.0;
    double m = std::fmod(fl, p);
    if (m < 0) m += p;
    int64_t c = int64_t(m);
    int64_t c1 = c + 1 == int64_t(p) ? 0 : c + 1;
    cell = int(c & 255);
    next = int(c1 & 255);
    frac = float(x - fl);
    if (frac >= 1.0f) frac = 0x1.fffffep-1f;  // x − ⌊x⌋ just below 1 can round up
    return true;
}

}  // namespace texbake

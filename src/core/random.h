#pragma once
// Stateless hashing for per-pixel random numbers: the same pixel, sample and
// salt give the same numbers on any thread, in any tile.

#include <cstdint>

namespace texbake {

/// A 32-bit integer hash with good avalanche (the "lowbias32" finaliser).
inline uint32_t hash32(uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
}

/// The part of hash32(a, b, c) that does not depend on a: where b and c
/// repeat across many a (a stratum and a salt across pixels), computing it
/// once and then hash32(a ^ key) gives the same bits for less.
inline uint32_t hash32Key(uint32_t b, uint32_t c) { return hash32(b ^ hash32(c + 0x9e3779b9U)); }

inline uint32_t hash32(uint32_t a, uint32_t b, uint32_t c) { return hash32(a ^ hash32Key(b, c)); }

/// A uniform float in [0, 1) from the top 24 bits of a hash.
inline float unitFloat(uint32_t h) { return float(h >> 8) * (1.0f / 16777216.0f); }

}  // namespace texbake

#include "io/sha1.h"

#include <cstdint>
#include <cstring>

namespace texbake::io {

namespace {

constexpr uint32_t rotl(uint32_t x, int n) { return x << n | x >> (32 - n); }

/// One 64-byte block into the state (FIPS 180-4 §6.1.2).
void compress(uint32_t h[5], const unsigned char* block) {
    uint32_t w[80];
    for (int t = 0; t < 16; ++t)
        w[t] = uint32_t(block[4 * t]) << 24 | uint32_t(block[4 * t + 1]) << 16 | uint32_t(block[4 * t + 2]) << 8 |
               block[4 * t + 3];
    for (int t = 16; t < 80; ++t) w[t] = rotl(w[t - 3] ^ w[t - 8] ^ w[t - 14] ^ w[t - 16], 1);
    uint32_t a = h[0], b = h[1], c = h[2], d = h[3], e = h[4];
    for (int t = 0; t < 80; ++t) {
        uint32_t f, k;
        if (t < 20) f = (b & c) | (~b & d), k = 0x5A827999u;
        else if (t < 40) f = b ^ c ^ d, k = 0x6ED9EBA1u;
        else if (t < 60) f = (b & c) | (b & d) | (c & d), k = 0x8F1BBCDCu;
        else f = b ^ c ^ d, k = 0xCA62C1D6u;
        const uint32_t temp = rotl(a, 5) + f + e + k + w[t];
        e = d;
        d = c;
        c = rotl(b, 30);
        b = a;
        a = temp;
    }
    h[0] += a;
    h[1] += b;
    h[2] += c;
    h[3] += d;
    h[4] += e;
}

}  // namespace

std::string sha1Hex(const void* data, size_t size) {
    uint32_t h[5] = {0x67452301u, 0xEFCDAB89u, 0x98BADCFEu, 0x10325476u, 0xC3D2E1F0u};
    const auto* p = static_cast<const unsigned char*>(data);
    size_t whole = size / 64 * 64;
    for (size_t i = 0; i < whole; i += 64) compress(h, p + i);
    // The tail, a 1 bit, zeros, and the length in bits (64-bit big-endian):
    // one block or two.
    unsigned char tail[128] = {};
    const size_t rest = size - whole;
    if (rest) std::memcpy(tail, p + whole, rest);
    tail[rest] = 0x80;
    const size_t blocks = rest + 1 + 8 <= 64 ? 1 : 2;
    const uint64_t bits = uint64_t(size) * 8;
    for (int k = 0; k < 8; ++k) tail[blocks * 64 - 1 - k] = (unsigned char)(bits >> (8 * k));
    for (size_t b = 0; b < blocks; ++b) compress(h, tail + 64 * b);
    static const char kHex[] = "0123456789ABCDEF";
    std::string out;
    for (uint32_t v : h)
        for (int s = 28; s >= 0; s -= 4) out += kHex[(v >> s) & 15];
    return out;
}

}  // namespace texbake::io

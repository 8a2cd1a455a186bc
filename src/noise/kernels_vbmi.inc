// One octave of Perlin noise for 64 samples with AVX-512 VBMI, included by
// kernels.inc in the avx512 build only. The same IEEE operations as
// octaveGeneric in the same order, so the same bits; what differs is how the
// integers are found:
//
// - The permutation table (256 bytes) lives in four zmm registers; a lookup
//   of 64 byte indices is two VPERMT2B (128 entries each) and a blend on the
//   index's top bit. Perlin's hash chain works modulo 256, which byte
//   arithmetic gives for free, so the 64 samples' cells are packed one byte
//   each: byte b of 32-bit lane j holds sample 16·b + j.
// - The gradient of hash h is (gx[h], gy[h], gz[h]) with entries 0 and ±1;
//   VPERMPS picks them by the hash's low four bits and
//   gx·x + gy·y + gz·z is exact in its products, so it equals Perlin's
//   ±u ± v up to the sign of a zero, which the final "+ 0" removes.
//
// - With a period p the cells are octaveGeneric's, computed the same way in
//   double (q = ⌊x⌋ − p·⌊⌊x⌋/p⌋ repaired into [0, p), next = q + 1 or 0 at
//   p), then packed as bytes like the others: their low byte is their value
//   modulo 256, as octaveGeneric reduces them.
//
// Handles the common case only: every |λ·p| < 2³¹. Anything else returns
// false and the caller takes octaveGeneric.

#include <immintrin.h>

namespace vbmi {

struct Tables {
    __m512i p0, p1, p2, p3;
    __m512 gx, gy, gz;
    explicit Tables(const NoiseLattice& l)
        : p0(_mm512_loadu_si512(l.perm)),
          p1(_mm512_loadu_si512(l.perm + 64)),
          p2(_mm512_loadu_si512(l.perm + 128)),
          p3(_mm512_loadu_si512(l.perm + 192)),
          gx(_mm512_load_ps(l.gradient[0])),
          gy(_mm512_load_ps(l.gradient[1])),
          gz(_mm512_load_ps(l.gradient[2])) {}
};

/// perm[i] for 64 byte indices.
inline __m512i lookup(const Tables& t, __m512i i) {
    __m512i lo = _mm512_permutex2var_epi8(t.p0, i, t.p1);
    __m512i hi = _mm512_permutex2var_epi8(t.p2, i, t.p3);
    return _mm512_mask_blend_epi8(_mm512_movepi8_mask(i), lo, hi);
}

/// Packs four groups of 16 int32 (bytes 0 of each) into one byte per
/// sample: byte b of lane j holds sample 16·b + j.
inline __m512i packBytes(const __m512i c[4]) {
    __m512i r = c[0];
    r = _mm512_mask_blend_epi8(0x2222222222222222ull, r, _mm512_slli_epi32(c[1], 8));
    r = _mm512_mask_blend_epi8(0x4444444444444444ull, r, _mm512_slli_epi32(c[2], 16));
    return _mm512_mask_blend_epi8(0x8888888888888888ull, r, _mm512_slli_epi32(c[3], 24));
}

/// Splits λ·in[0..m) into fractions (4 groups of 16 floats), cells and next
/// cells (mod `period`, then mod 256) packed as bytes. False when some lane
/// is not finite or |⌊λ·x⌋| ≥ 2³¹; kInRange: the caller knows every lane is
/// finite with |λ·x| < 2³¹ − 1 (inRange), and the test is left out.
template <bool kFull, bool kInRange = false>
inline bool split(const double* in, double lambda, size_t m, int64_t period, __m512 frac[4], __m512i& cells,
                  __m512i& next) {
    const __m512d lam = _mm512_set1_pd(lambda), lim = _mm512_set1_pd(2147483648.0);
    const __m512 belowOne = _mm512_set1_ps(0x1.fffffep-1f);
    const double pd = double(period), invP = 1.0 / pd;
    const __m512d P = _mm512_set1_pd(pd), IP = _mm512_set1_pd(invP), zero = _mm512_setzero_pd(),
                  one = _mm512_set1_pd(1.0);
    __mmask8 good = 0xFF;
    __m512i c[4], c1[4];
    for (int g = 0; g < 4; ++g) {
        __m256 f[2];
        __m256i ci[2], ci1[2];
        for (int h = 0; h < 2; ++h) {
            size_t off = size_t(16 * g + 8 * h);
            __m512d d;
            if (kFull) {
                d = _mm512_mul_pd(_mm512_loadu_pd(in + off), lam);
            } else {
                __mmask8 lm = off >= m ? 0 : m - off >= 8 ? 0xFF : __mmask8((1u << (m - off)) - 1);
                d = _mm512_mul_pd(_mm512_maskz_loadu_pd(lm, in + off), lam);
            }
            __m512d fl = _mm512_roundscale_pd(d, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
            if (!kInRange) good &= _mm512_cmp_pd_mask(_mm512_abs_pd(fl), lim, _CMP_LT_OQ);  // false for NaN too
            f[h] = _mm512_cvtpd_ps(_mm512_sub_pd(d, fl));
            if (period > 0) {  // splitAxis's q and q1, operation for operation
                __m512d q = _mm512_sub_pd(
                    fl, _mm512_mul_pd(P, _mm512_roundscale_pd(_mm512_mul_pd(fl, IP),
                                                              _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC)));
                q = _mm512_mask_add_pd(q, _mm512_cmp_pd_mask(q, zero, _CMP_LT_OQ), q, P);
                q = _mm512_mask_sub_pd(q, _mm512_cmp_pd_mask(q, P, _CMP_GE_OQ), q, P);
                __m512d q1 = _mm512_add_pd(q, one);
                q1 = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(q1, P, _CMP_EQ_OQ), q1, zero);
                ci[h] = _mm512_cvttpd_epi32(q);
                ci1[h] = _mm512_cvttpd_epi32(q1);
            } else {
                ci[h] = _mm512_cvttpd_epi32(fl);
            }
        }
        // x − ⌊x⌋ just below 1 can round up to 1 as a float.
        frac[g] = _mm512_min_ps(_mm512_insertf32x8(_mm512_castps256_ps512(f[0]), f[1], 1), belowOne);
        c[g] = _mm512_inserti64x4(_mm512_castsi256_si512(ci[0]), ci[1], 1);
        if (period > 0) c1[g] = _mm512_inserti64x4(_mm512_castsi256_si512(ci1[0]), ci1[1], 1);
    }
    if (good != 0xFF) return false;
    cells = packBytes(c);
    next = period > 0 ? packBytes(c1) : _mm512_add_epi8(cells, _mm512_set1_epi8(1));
    return true;
}

/// split for an axis whose m values are all `v` (a tile row's y; z on the
/// plane): the same operations on the one value, broadcast — the lanes
/// split would give, each equal. The period's reduction is splitAxis's,
/// written out: a call here spills the octave's vector state around it
/// (docs/performance.md, "Choices measured in the code").
inline bool splitUniform(double v, double lambda, int64_t period, __m512 frac[4], __m512i& cells,
                         __m512i& next) {
    const double d = v * lambda, fl = std::floor(d);
    if (!(std::abs(fl) < 2147483648.0)) return false;  // false for NaN too
    const float f = std::min(float(d - fl), 0x1.fffffep-1f);
    int32_t c, c1;
    if (period > 0) {
        const double pd = double(period), invP = 1.0 / pd;
        double q = fl - pd * std::floor(fl * invP);
        q = q < 0 ? q + pd : q;
        q = q >= pd ? q - pd : q;
        const double q1 = q + 1 == pd ? 0.0 : q + 1;
        c = int32_t(q);
        c1 = int32_t(q1);
    } else {
        c = int32_t(fl);
        c1 = c + 1;
    }
    for (int g = 0; g < 4; ++g) frac[g] = _mm512_set1_ps(f);
    cells = _mm512_set1_epi8(char(c & 0xff));  // the packed bytes: each cell's low byte
    next = _mm512_set1_epi8(char(c1 & 0xff));
    return true;
}

inline __m512 fade(__m512 t) {  // t·t·t·(t·(t·6 − 15) + 10), in that order
    __m512 a = _mm512_mul_ps(_mm512_mul_ps(t, t), t);
    __m512 b = _mm512_sub_ps(_mm512_mul_ps(t, _mm512_set1_ps(6)), _mm512_set1_ps(15));
    b = _mm512_add_ps(_mm512_mul_ps(t, b), _mm512_set1_ps(10));
    return _mm512_mul_ps(a, b);
}

inline __m512 lerp(__m512 t, __m512 a, __m512 b) { return _mm512_add_ps(a, _mm512_mul_ps(t, _mm512_sub_ps(b, a))); }

inline __m512 grad(const Tables& t, __m512i h, __m512 x, __m512 y, __m512 z) {
    __m512 r = _mm512_mul_ps(_mm512_permutexvar_ps(h, t.gx), x);
    r = _mm512_fmadd_ps(_mm512_permutexvar_ps(h, t.gy), y, r);  // exact: the product is 0 or ±y
    return _mm512_fmadd_ps(_mm512_permutexvar_ps(h, t.gz), z, r);
}

/// Where an octave's 64 values go: stored to `out`, or (`sum`) added to
/// it as amp·v (fbm) or amp·|v| (turbulence) — octaveSums' own operations
/// for an octave every sample has whole, without the values' round trip
/// through memory.
struct OctaveOut {
    float* out;
    bool sum = false, absolute = false;
    float amp = 0;
};

/// The corners' gradients and Perlin's blend for the four groups of 16
/// samples; h: the eight corners' hashes (000, 100, 010, 110, 001, 101, 011,
/// 111 as xyz), packed as split packs. kUniform: 0 general; 1 z the same for
/// every sample; 2 y and z. Each gradient has exactly two non-zero entries,
/// both ±1 (Perlin's and pbrt's rules alike), so gx·x + gy·y + gz·z is one
/// rounding of the sum of its two non-zero products in whatever order it is
/// added, up to the sign of a zero, which the final "+ 0" removes: a
/// uniform axis's terms can be tabled once per octave (16 lanes, one per
/// hash) and picked with the x term's VPERMPS — 2 permutes and an FMA a
/// corner with y and z uniform instead of 3 permutes, a product and 2 FMAs.
template <bool kFull, int kUniform>
inline void blendGroups(const Tables& t, const __m512i h[8], const __m512 fx[4], const __m512 fy[4],
                        const __m512 fz[4], size_t m, const OctaveOut& o) {
    const __m512 k1 = _mm512_set1_ps(1), zero = _mm512_setzero_ps();
    // Corner c's uniform part, c = 4·cz + 2·cy + cx as in h: by (y_c, z_c) for
    // kUniform 2 (table c >> 1), by z_c for 1 (table c >> 2).
    __m512 T[4];
    if (kUniform == 2) {
        const __m512 y = fy[0], z = fz[0], y1 = _mm512_sub_ps(y, k1), z1 = _mm512_sub_ps(z, k1);
        const __m512 ys[2] = {y, y1}, zs[2] = {z, z1};
        for (int c = 0; c < 4; ++c) T[c] = _mm512_fmadd_ps(t.gz, zs[c >> 1], _mm512_mul_ps(t.gy, ys[c & 1]));
    } else if (kUniform == 1) {
        T[0] = _mm512_mul_ps(t.gz, fz[0]);
        T[1] = _mm512_mul_ps(t.gz, _mm512_sub_ps(fz[0], k1));
    }
    for (int g = 0; g < 4; ++g) {
        if (!kFull && size_t(16 * g) >= m) break;
        const unsigned sh = unsigned(8 * g);
        __m512 x = fx[g], y = fy[g], z = fz[g];
        __m512 x1 = _mm512_sub_ps(x, k1), y1 = _mm512_sub_ps(y, k1), z1 = _mm512_sub_ps(z, k1);
        __m512 u = fade(x), v = fade(y), w = fade(z);
        __m512 gr[8];
        for (int c = 0; c < 8; ++c) {
            const __m512i hc = _mm512_srli_epi32(h[c], sh);  // VPERMPS reads bits 0–3 only
            const __m512 xo = c & 1 ? x1 : x, yo = c & 2 ? y1 : y, zo = c & 4 ? z1 : z;
            if (kUniform == 2)
                gr[c] = _mm512_fmadd_ps(_mm512_permutexvar_ps(hc, t.gx), xo, _mm512_permutexvar_ps(hc, T[c >> 1]));
            else if (kUniform == 1)
                gr[c] = _mm512_fmadd_ps(_mm512_permutexvar_ps(hc, t.gx), xo,
                                        _mm512_fmadd_ps(_mm512_permutexvar_ps(hc, t.gy), yo,
                                                        _mm512_permutexvar_ps(hc, T[c >> 2])));
            else
                gr[c] = grad(t, hc, xo, yo, zo);
        }
        __m512 r = lerp(w, lerp(v, lerp(u, gr[0], gr[1]), lerp(u, gr[2], gr[3])),
                        lerp(v, lerp(u, gr[4], gr[5]), lerp(u, gr[6], gr[7])));
        r = _mm512_add_ps(r, zero);
        float* at = o.out + 16 * g;
        const size_t left = m - size_t(16 * g);
        const __mmask16 keep = kFull || left >= 16 ? 0xFFFF : __mmask16((1u << left) - 1);
        if (o.sum) {
            const __m512 a = _mm512_mul_ps(_mm512_set1_ps(o.amp), o.absolute ? _mm512_abs_ps(r) : r);
            r = _mm512_add_ps(kFull ? _mm512_loadu_ps(at) : _mm512_maskz_loadu_ps(keep, at), a);
        }
        if (kFull)
            _mm512_storeu_ps(at, r);
        else
            _mm512_mask_storeu_ps(at, keep, r);
    }
}

/// For m ≤ 64 values: the largest |x[i]| as its bit pattern (comparing the
/// bits of non-negative doubles as integers orders them, and a NaN's exceed
/// infinity's), and whether all m are the same, bit for bit. One pass of
/// masked loads (a plain loop here compiled to scalar code for the
/// comparison; docs/performance.md, "Choices measured in the code").
inline void axisBounds(const double* x, size_t m, uint64_t& big, bool& same) {
    const __m512i absMask = _mm512_set1_epi64(0x7fffffffffffffffll);
    const __m512i first = _mm512_set1_epi64(_mm_cvtsi128_si64(_mm_castpd_si128(_mm_load_sd(x))));
    __m512i mx = _mm512_setzero_si512(), diff = _mm512_setzero_si512();
    for (size_t i = 0; i < m; i += 8) {
        const __mmask8 k = m - i >= 8 ? 0xFF : __mmask8((1u << (m - i)) - 1);
        const __m512i b = _mm512_maskz_loadu_epi64(k, x + i);
        mx = _mm512_max_epu64(mx, _mm512_and_si512(b, absMask));
        diff = _mm512_or_si512(diff, _mm512_maskz_xor_epi64(k, b, first));
    }
    big = uint64_t(_mm512_reduce_max_epu64(mx));
    same = _mm512_test_epi64_mask(diff, diff) == 0;
}

/// Perlin's hash chain where y and z are the same over many chunks (a row
/// of the plane): each corner's hash P[P[P[x] + y'] + z'] then depends on x
/// alone, for y' = Y or Y1 and z' = Z or Z1, so it is tabled over all 256
/// cells once and each corner is one lookup of X or X1 — 8 lookups a chunk
/// instead of 14 and 12 byte additions. A slot keeps one octave's tables,
/// built and kept as RowTables says (a chunk whose cells differ from its
/// predecessor's takes the chain).
struct RowHashes {
    alignas(64) uint8_t s[4][256];  ///< by corner (y', z'): (Y, Z), (Y1, Z), (Y, Z1), (Y1, Z1)
    RowTables state;
};

/// One slot per octave of an octave sum (octaves past kSlots take the chain).
struct RowCache {
    static constexpr int kSlots = 8;
    RowHashes slot[kSlots];
};

/// The tables of `r` for the cells Y, Y1, Z and Z1 = Z + dz (bytes).
inline void buildRowHashes(const Tables& t, __m512i Y, __m512i Y1, __m512i Z, __m512i dz, RowHashes& r) {
    const __m512i perm[4] = {t.p0, t.p1, t.p2, t.p3};  // P[x] for x = 64·k + byte
    for (int k = 0; k < 4; ++k) {
        const __m512i A = _mm512_add_epi8(lookup(t, _mm512_add_epi8(perm[k], Y)), Z);
        const __m512i B = _mm512_add_epi8(lookup(t, _mm512_add_epi8(perm[k], Y1)), Z);
        _mm512_store_si512(r.s[0] + 64 * k, lookup(t, A));
        _mm512_store_si512(r.s[1] + 64 * k, lookup(t, B));
        _mm512_store_si512(r.s[2] + 64 * k, lookup(t, _mm512_add_epi8(A, dz)));
        _mm512_store_si512(r.s[3] + 64 * k, lookup(t, _mm512_add_epi8(B, dz)));
    }
}

/// table[i] for 64 byte indices, the table 256 bytes in memory.
inline __m512i lookupIn(const uint8_t* table, __m512i i) {
    __m512i lo = _mm512_permutex2var_epi8(_mm512_load_si512(table), i, _mm512_load_si512(table + 64));
    __m512i hi = _mm512_permutex2var_epi8(_mm512_load_si512(table + 128), i, _mm512_load_si512(table + 192));
    return _mm512_mask_blend_epi8(_mm512_movepi8_mask(i), lo, hi);
}

/// The 64-sample body; kFull: m = 64, no masks; kInRange: split's;
/// `uniform`: bits 0, 1, 2 for the axes (x, y, z) whose values are all the same.
template <bool kFull, bool kInRange>
inline bool octaveN(const NoiseLattice& l, const double* px, const double* py, const double* pz, double lambda,
                    size_t m, const NoisePeriod& per, const OctaveOut& out, unsigned uniform, RowHashes* row) {
    __m512 fx[4], fy[4], fz[4];
    __m512i X, Y, Z, X1, Y1, Z1;
    auto axis = [&](unsigned bit, const double* p, int64_t period, __m512* f, __m512i& c, __m512i& c1) {
        return uniform & bit ? splitUniform(p[0], lambda, period, f, c, c1)
                             : split<kFull, kInRange>(p, lambda, m, period, f, c, c1);
    };
    if (!axis(1, px, per.x, fx, X, X1) || !axis(2, py, per.y, fy, Y, Y1) || !axis(4, pz, per.z, fz, Z, Z1))
        return false;
    const Tables t(l);
    const __m512i dz = _mm512_sub_epi8(Z1, Z);  // 1, or 1 − p at the wrap
    if ((uniform & 6) == 6 && row) {
        // Every byte of Y (Y1, Z, Z1) is the same: the key is their first bytes.
        const uint32_t key = uint32_t(_mm_extract_epi8(_mm512_castsi512_si128(Y), 0)) |
                             uint32_t(_mm_extract_epi8(_mm512_castsi512_si128(Y1), 0)) << 8 |
                             uint32_t(_mm_extract_epi8(_mm512_castsi512_si128(Z), 0)) << 16 |
                             uint32_t(_mm_extract_epi8(_mm512_castsi512_si128(Z1), 0)) << 24;
        if (row->state.ready(key, [&] { buildRowHashes(t, Y, Y1, Z, dz, *row); })) {
            const __m512i h[8] = {lookupIn(row->s[0], X), lookupIn(row->s[0], X1), lookupIn(row->s[1], X),
                                  lookupIn(row->s[1], X1), lookupIn(row->s[2], X), lookupIn(row->s[2], X1),
                                  lookupIn(row->s[3], X), lookupIn(row->s[3], X1)};
            blendGroups<kFull, 2>(t, h, fx, fy, fz, m, out);
            return true;
        }
    }
    // Perlin's hash chain P[P[P[X] + Y] + Z] for the eight corners, mod 256.
    __m512i PX = lookup(t, X), PX1 = lookup(t, X1);
    __m512i AA = _mm512_add_epi8(lookup(t, _mm512_add_epi8(PX, Y)), Z);
    __m512i AB = _mm512_add_epi8(lookup(t, _mm512_add_epi8(PX, Y1)), Z);
    __m512i BA = _mm512_add_epi8(lookup(t, _mm512_add_epi8(PX1, Y)), Z);
    __m512i BB = _mm512_add_epi8(lookup(t, _mm512_add_epi8(PX1, Y1)), Z);
    __m512i h000 = lookup(t, AA), h100 = lookup(t, BA), h010 = lookup(t, AB), h110 = lookup(t, BB);
    __m512i h001 = lookup(t, _mm512_add_epi8(AA, dz)), h101 = lookup(t, _mm512_add_epi8(BA, dz));
    __m512i h011 = lookup(t, _mm512_add_epi8(AB, dz)), h111 = lookup(t, _mm512_add_epi8(BB, dz));
    const __m512i h[8] = {h000, h100, h010, h110, h001, h101, h011, h111};
    if ((uniform & 6) == 6)
        blendGroups<kFull, 2>(t, h, fx, fy, fz, m, out);
    else if (uniform & 4)
        blendGroups<kFull, 1>(t, h, fx, fy, fz, m, out);
    else
        blendGroups<kFull, 0>(t, h, fx, fy, fz, m, out);
    return true;
}

/// Double lanes a + t·(b − a), as gradientCorners' lerpD.
inline __m512d lerpD(__m512d t, __m512d a, __m512d b) { return _mm512_add_pd(a, _mm512_mul_pd(t, _mm512_sub_pd(b, a))); }

/// x·x·x·(x·(x·6 − 15) + 10) and 30·x·x·(x − 1)·(x − 1), in that order.
inline void fadeD(__m512d x, __m512d& f, __m512d& df) {
    const __m512d one = _mm512_set1_pd(1);
    __m512d b = _mm512_sub_pd(_mm512_mul_pd(x, _mm512_set1_pd(6)), _mm512_set1_pd(15));
    b = _mm512_add_pd(_mm512_mul_pd(x, b), _mm512_set1_pd(10));
    f = _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(x, x), x), b);
    __m512d x1 = _mm512_sub_pd(x, one);
    df = _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(30), x), x), x1), x1);
}

/// gradientCorners for 64 samples (m ≤ 64, every |x| < 2³¹, all finite):
/// the hash chain as octaveN finds it, the corners' gradients by VPERMPS,
/// then gradientCorners' double arithmetic operation for operation, eight
/// samples a vector, so the same bits. False: the caller takes the general path.
inline bool gradient(const NoiseLattice& l, const double* px, const double* py, const double* pz, size_t m,
                     const NoisePeriod& per, double* outX, double* outY, double* outZ) {
    __m512 fx[4], fy[4], fz[4];
    __m512i X, Y, Z, X1, Y1, Z1;
    const bool full = m == 64;
    if (full ? !split<true>(px, 1.0, m, per.x, fx, X, X1) || !split<true>(py, 1.0, m, per.y, fy, Y, Y1) ||
                   !split<true>(pz, 1.0, m, per.z, fz, Z, Z1)
             : !split<false>(px, 1.0, m, per.x, fx, X, X1) || !split<false>(py, 1.0, m, per.y, fy, Y, Y1) ||
                   !split<false>(pz, 1.0, m, per.z, fz, Z, Z1))
        return false;
    const Tables t(l);
    const __m512i dz = _mm512_sub_epi8(Z1, Z);
    const __m512i PX = lookup(t, X), PX1 = lookup(t, X1);
    const __m512i hA = _mm512_add_epi8(lookup(t, _mm512_add_epi8(PX, Y)), Z);
    const __m512i hAY1 = _mm512_add_epi8(lookup(t, _mm512_add_epi8(PX, Y1)), Z);
    const __m512i hB = _mm512_add_epi8(lookup(t, _mm512_add_epi8(PX1, Y)), Z);
    const __m512i hBY1 = _mm512_add_epi8(lookup(t, _mm512_add_epi8(PX1, Y1)), Z);
    // Corner c = 4·ci + 2·cj + ck, in gradientCorners' order.
    const __m512i hash[8] = {lookup(t, hA),   lookup(t, _mm512_add_epi8(hA, dz)),
                             lookup(t, hAY1), lookup(t, _mm512_add_epi8(hAY1, dz)),
                             lookup(t, hB),   lookup(t, _mm512_add_epi8(hB, dz)),
                             lookup(t, hBY1), lookup(t, _mm512_add_epi8(hBY1, dz))};
    const __m512d one = _mm512_set1_pd(1);
    for (int g = 0; g < 4; ++g) {
        if (size_t(16 * g) >= m) break;
        const unsigned sh = unsigned(8 * g);
        __m512 cgx[8], cgy[8], cgz[8];  // 16 samples' corner gradients, as floats (0, ±1)
        for (int c = 0; c < 8; ++c) {
            const __m512i h = _mm512_srli_epi32(hash[c], sh);  // VPERMPS reads bits 0–3 only
            cgx[c] = _mm512_permutexvar_ps(h, t.gx);
            cgy[c] = _mm512_permutexvar_ps(h, t.gy);
            cgz[c] = _mm512_permutexvar_ps(h, t.gz);
        }
        for (int half = 0; half < 2; ++half) {
            const size_t off = size_t(16 * g + 8 * half);
            if (off >= m) break;
            auto lo = [half](__m512 v) {
                return _mm512_cvtps_pd(half ? _mm512_extractf32x8_ps(v, 1) : _mm512_castps512_ps256(v));
            };
            const __m512d x = lo(fx[g]), y = lo(fy[g]), z = lo(fz[g]);
            const __m512d x1 = _mm512_sub_pd(x, one), y1 = _mm512_sub_pd(y, one), z1 = _mm512_sub_pd(z, one);
            __m512d u, v, w, du, dv, dw;
            fadeD(x, u, du);
            fadeD(y, v, dv);
            fadeD(z, w, dw);
            __m512d gx[8], gy[8], gz[8], d[8];
            for (int c = 0; c < 8; ++c) {
                gx[c] = lo(cgx[c]);
                gy[c] = lo(cgy[c]);
                gz[c] = lo(cgz[c]);
                const __m512d ox = c & 4 ? x1 : x, oy = c & 2 ? y1 : y, oz = c & 1 ? z1 : z;
                d[c] = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(gx[c], ox), _mm512_mul_pd(gy[c], oy)),
                                     _mm512_mul_pd(gz[c], oz));
            }
            auto blend = [&](const __m512d* a) {
                return lerpD(u, lerpD(v, lerpD(w, a[0], a[1]), lerpD(w, a[2], a[3])),
                             lerpD(v, lerpD(w, a[4], a[5]), lerpD(w, a[6], a[7])));
            };
            const __m512d rx = _mm512_add_pd(
                blend(gx), _mm512_mul_pd(du, _mm512_sub_pd(lerpD(v, lerpD(w, d[4], d[5]), lerpD(w, d[6], d[7])),
                                                           lerpD(v, lerpD(w, d[0], d[1]), lerpD(w, d[2], d[3])))));
            const __m512d ry = _mm512_add_pd(
                blend(gy), _mm512_mul_pd(dv, lerpD(u, _mm512_sub_pd(lerpD(w, d[2], d[3]), lerpD(w, d[0], d[1])),
                                                   _mm512_sub_pd(lerpD(w, d[6], d[7]), lerpD(w, d[4], d[5])))));
            const __m512d rz = _mm512_add_pd(
                blend(gz), _mm512_mul_pd(dw, lerpD(u, lerpD(v, _mm512_sub_pd(d[1], d[0]), _mm512_sub_pd(d[3], d[2])),
                                                   lerpD(v, _mm512_sub_pd(d[5], d[4]), _mm512_sub_pd(d[7], d[6])))));
            const __mmask8 keep = m - off >= 8 ? 0xFF : __mmask8((1u << (m - off)) - 1);
            _mm512_mask_storeu_pd(outX + off, keep, rx);
            _mm512_mask_storeu_pd(outY + off, keep, ry);
            _mm512_mask_storeu_pd(outZ + off, keep, rz);
        }
    }
    return true;
}

inline bool octaveFast(const NoiseLattice& l, const double* px, const double* py, const double* pz, double lambda,
                   size_t m, const NoisePeriod& per, const OctaveOut& out, bool inRange, unsigned uniform,
                       RowHashes* row) {
    if (inRange)
        return m == 64 ? octaveN<true, true>(l, px, py, pz, lambda, m, per, out, uniform, row)
                       : octaveN<false, true>(l, px, py, pz, lambda, m, per, out, uniform, row);
    return m == 64 ? octaveN<true, false>(l, px, py, pz, lambda, m, per, out, uniform, row)
                   : octaveN<false, false>(l, px, py, pz, lambda, m, per, out, uniform, row);
}

}  // namespace vbmi

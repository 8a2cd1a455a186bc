// The row path of the builds without VBMI (included by kernels.inc): a chunk
// whose y and z are each one value chunk after chunk — a row of the plane,
// a row of `texbake::fbm`'s callers. Each corner's gradient then depends on
// the x cell alone, so it is tabled over the 256 cells, as coefficients
// (gx, gy, gz), once per octave and set of y and z cells; and its y and z
// terms ty = gy·y′ + gz·z′ once per row (they depend on the fractions). A
// corner is then gx·x + ty: one lookup of each table where the chain took
// seven lookups and the gradient rule's selects.
//
// Same bits as blendCorners: every gradient has exactly two non-zero
// entries, both ±1, so gx·x, gy·y′ and gz·z′ are exact, and where x is one
// of the two, ty is the other term exactly and gx·x + ty is the rule's one
// rounding of the same two values; where it is not, ty is the rule's sum
// and gx·x is ±0. Only the sign of a zero can differ, and no operation after
// it depends on that sign but the last, whose + 0 the paths share.
//
// AVX2 (avx2 and avx512 builds): the tables by corner, then cell, with the
// first 8 cells again at the end, so the cells of 8 consecutive samples that
// lie within 8 of the first one (always, once the octave clamp leaves less
// than about one cell a sample) are one load and one in-register permute per
// table; other groups gather. SSE2 (the x86-64 base build): the tables by
// cell, then corner, so one sample's 4 corners are one load. Elsewhere
// (aarch64's base build): plain loops.

/// 256 cells and the first 8 again (a window of 8 may start at any cell).
constexpr int kRowCells = 264;

/// One octave's tables for one row (the corners (y′, z′) = (Y, Z), (Y1, Z),
/// (Y, Z1), (Y1, Z1), as blendCorners's g000, g010, g001, g011).
struct RowHashes {
#if TEXBAKE_ROW_SSE2
    alignas(16) float gx[256][4], gy[256][4], gz[256][4], ty[256][4];  ///< by cell, then corner
#else
    alignas(32) float gx[4][kRowCells], gy[4][kRowCells], gz[4][kRowCells], ty[4][kRowCells];  ///< by corner, then cell
#endif
    RowTables state;                         ///< the y and z cells gx, gy and gz are for
    const NoiseLattice* lattice = nullptr;  ///< the lattice they are for
    bool tyValid = false;                    ///< ty is for the fractions below and the tables' cells
    uint32_t tyY = 0, tyZ = 0;               ///< the fractions' bits
};

inline float& rowAt(float (&t)[256][4], int k, int c) { return t[c][k]; }
inline float& rowAt(float (&t)[4][kRowCells], int k, int c) { return t[k][c]; }
inline float rowAt(const float (&t)[256][4], int k, int c) { return t[c][k]; }
inline float rowAt(const float (&t)[4][kRowCells], int k, int c) { return t[k][c]; }

/// One slot per octave of an octave sum (octaves past kSlots take the chain).
struct RowCache {
    static constexpr int kSlots = 8;
    RowHashes slot[kSlots];
};

/// This thread's row tables, kept from call to call (a caller baking row by
/// row reuses the previous row's tables wherever its cells repeat); on the
/// heap (8 slots of 16 KB), made on the thread's first row.
inline RowCache& threadRowCache() {
    thread_local std::unique_ptr<RowCache> cache;
    if (!cache) cache.reset(new RowCache);
    return *cache;
}

/// gx, gy, gz for the cells Y, Y1, Z, Z1: the lattice's gradient vectors
/// (noise.h) of each corner's hash P[P[P[c] + y′] + z′].
inline void buildCoefficients(const NoiseLattice& l, int32_t Yc, int32_t Y1c, int32_t Zc, int32_t Z1c, RowHashes& r) {
    const int32_t* P = l.perm32;
    const int32_t dz = Z1c - Zc;
    for (int c = 0; c < 256; ++c) {
        const int32_t A = P[P[c] + Yc] + Zc, B = P[P[c] + Y1c] + Zc;
        const int32_t h[4] = {P[A] & 15, P[B] & 15, P[A + dz] & 15, P[B + dz] & 15};
        for (int k = 0; k < 4; ++k) {
            rowAt(r.gx, k, c) = l.gradient[0][h[k]];
            rowAt(r.gy, k, c) = l.gradient[1][h[k]];
            rowAt(r.gz, k, c) = l.gradient[2][h[k]];
        }
    }
#if !TEXBAKE_ROW_SSE2
    for (int k = 0; k < 4; ++k)
        for (int c = 256; c < kRowCells; ++c) {
            r.gx[k][c] = r.gx[k][c - 256];
            r.gy[k][c] = r.gy[k][c - 256];
            r.gz[k][c] = r.gz[k][c - 256];
        }
#endif
    r.tyValid = false;
}

/// ty = gy·y′ + gz·z′ for the row's fractions y and z (y′ = y or y − 1, z′ =
/// z or z − 1, as blendCorners computes them).
inline void buildTy(RowHashes& r, float y, float z) {
    const float yk[4] = {y, y - 1, y, y - 1}, zk[4] = {z, z, z - 1, z - 1};
#if TEXBAKE_ROW_SSE2
    for (int c = 0; c < 256; ++c)
        for (int k = 0; k < 4; ++k) r.ty[c][k] = r.gy[c][k] * yk[k] + r.gz[c][k] * zk[k];
#else
    for (int k = 0; k < 4; ++k)
        for (int c = 0; c < kRowCells; ++c) r.ty[k][c] = r.gy[k][c] * yk[k] + r.gz[k][c] * zk[k];
#endif
}

/// Samples i0..m−1 one at a time: blendCorners's values, from the tables.
inline void blendRowPlain(const RowHashes& r, const int32_t* X, const int32_t* X1, const float* fx, float v, float w,
                          const int32_t* ok, float* out, size_t i0, size_t m) {
    for (size_t i = i0; i < m; ++i) {
        const float x = fx[i], x1 = x - 1, u = fade(x);
        const int a = X[i], b = X1[i];
        float g[4][2];
        for (int k = 0; k < 4; ++k) {
            g[k][0] = rowAt(r.gx, k, a) * x + rowAt(r.ty, k, a);
            g[k][1] = rowAt(r.gx, k, b) * x1 + rowAt(r.ty, k, b);
        }
        const float res = lerp(w, lerp(v, lerp(u, g[0][0], g[0][1]), lerp(u, g[1][0], g[1][1])),
                               lerp(v, lerp(u, g[2][0], g[2][1]), lerp(u, g[3][0], g[3][1])));
        out[i] = ok[i] ? res + 0.0f : 0.0f;
    }
}

#if TEXBAKE_ROW_AVX2
inline __m256 lerp8(__m256 t, __m256 a, __m256 b) { return _mm256_add_ps(a, _mm256_mul_ps(t, _mm256_sub_ps(b, a))); }

/// fade(t) in lattice.h's order: ((t·t)·t)·((t·(t·6 − 15)) + 10).
inline __m256 fade8(__m256 t) {
    const __m256 t3 = _mm256_mul_ps(_mm256_mul_ps(t, t), t);
    const __m256 in = _mm256_mul_ps(t, _mm256_sub_ps(_mm256_mul_ps(t, _mm256_set1_ps(6)), _mm256_set1_ps(15)));
    return _mm256_mul_ps(t3, _mm256_add_ps(in, _mm256_set1_ps(10)));
}

inline void blendRow(const RowHashes& r, const int32_t* X, const int32_t* X1, const float* fx, float v, float w,
                     const int32_t* ok, float* out, size_t m) {
    const __m256 vv = _mm256_set1_ps(v), vw = _mm256_set1_ps(w), one = _mm256_set1_ps(1);
    const __m256i cellMask = _mm256_set1_epi32(255), seven = _mm256_set1_epi32(7);
    size_t i = 0;
    for (; i + 8 <= m; i += 8) {
        const __m256i a = _mm256_load_si256(reinterpret_cast<const __m256i*>(X + i));
        const __m256i b = _mm256_load_si256(reinterpret_cast<const __m256i*>(X1 + i));
        const __m256 x = _mm256_load_ps(fx + i), x1 = _mm256_sub_ps(x, one), u = fade8(x);
        const int first = X[i];
        const __m256i base = _mm256_set1_epi32(first);
        const __m256i da = _mm256_and_si256(_mm256_sub_epi32(a, base), cellMask);
        const __m256i db = _mm256_and_si256(_mm256_sub_epi32(b, base), cellMask);
        const bool window = _mm256_movemask_epi8(_mm256_cmpgt_epi32(_mm256_max_epu32(da, db), seven)) == 0;
        __m256 l[4];
        for (int k = 0; k < 4; ++k) {
            __m256 ga, gb;
            if (window) {
                const __m256 gxw = _mm256_loadu_ps(&r.gx[k][first]), tyw = _mm256_loadu_ps(&r.ty[k][first]);
                ga = _mm256_fmadd_ps(_mm256_permutevar8x32_ps(gxw, da), x, _mm256_permutevar8x32_ps(tyw, da));
                gb = _mm256_fmadd_ps(_mm256_permutevar8x32_ps(gxw, db), x1, _mm256_permutevar8x32_ps(tyw, db));
            } else {
                ga = _mm256_fmadd_ps(_mm256_i32gather_ps(r.gx[k], a, 4), x, _mm256_i32gather_ps(r.ty[k], a, 4));
                gb = _mm256_fmadd_ps(_mm256_i32gather_ps(r.gx[k], b, 4), x1, _mm256_i32gather_ps(r.ty[k], b, 4));
            }
            l[k] = lerp8(u, ga, gb);  // the fused product is exact (gx is 0 or ±1)
        }
        const __m256 res = lerp8(vw, lerp8(vv, l[0], l[1]), lerp8(vv, l[2], l[3]));
        const __m256 good = _mm256_castsi256_ps(_mm256_cmpgt_epi32(
            _mm256_load_si256(reinterpret_cast<const __m256i*>(ok + i)), _mm256_setzero_si256()));
        _mm256_store_ps(out + i, _mm256_and_ps(_mm256_add_ps(res, _mm256_setzero_ps()), good));
    }
    blendRowPlain(r, X, X1, fx, v, w, ok, out, i, m);
}
#elif TEXBAKE_ROW_SSE2
inline __m128 lerp4(__m128 t, __m128 a, __m128 b) { return _mm_add_ps(a, _mm_mul_ps(t, _mm_sub_ps(b, a))); }

inline __m128 fade4(__m128 t) {
    const __m128 t3 = _mm_mul_ps(_mm_mul_ps(t, t), t);
    const __m128 in = _mm_mul_ps(t, _mm_sub_ps(_mm_mul_ps(t, _mm_set1_ps(6)), _mm_set1_ps(15)));
    return _mm_mul_ps(t3, _mm_add_ps(in, _mm_set1_ps(10)));
}

template <int j>
inline __m128 lane(__m128 v) {
    return _mm_shuffle_ps(v, v, _MM_SHUFFLE(j, j, j, j));
}

/// One sample's four x-lerps lerp(u, g_a, g_b), a corner a lane.
template <int j>
inline __m128 sampleLerps(const RowHashes& r, int a, int b, __m128 x, __m128 x1, __m128 u) {
    const __m128 ga = _mm_add_ps(_mm_mul_ps(_mm_load_ps(r.gx[a]), lane<j>(x)), _mm_load_ps(r.ty[a]));
    const __m128 gb = _mm_add_ps(_mm_mul_ps(_mm_load_ps(r.gx[b]), lane<j>(x1)), _mm_load_ps(r.ty[b]));
    return lerp4(lane<j>(u), ga, gb);
}

inline void blendRow(const RowHashes& r, const int32_t* X, const int32_t* X1, const float* fx, float v, float w,
                     const int32_t* ok, float* out, size_t m) {
    const __m128 vv = _mm_set1_ps(v), vw = _mm_set1_ps(w), one = _mm_set1_ps(1);
    size_t i = 0;
    for (; i + 4 <= m; i += 4) {
        const __m128 x = _mm_load_ps(fx + i), x1 = _mm_sub_ps(x, one), u = fade4(x);
        __m128 l0 = sampleLerps<0>(r, X[i], X1[i], x, x1, u), l1 = sampleLerps<1>(r, X[i + 1], X1[i + 1], x, x1, u);
        __m128 l2 = sampleLerps<2>(r, X[i + 2], X1[i + 2], x, x1, u);
        __m128 l3 = sampleLerps<3>(r, X[i + 3], X1[i + 3], x, x1, u);
        _MM_TRANSPOSE4_PS(l0, l1, l2, l3);  // now a corner a vector, a sample a lane
        const __m128 res = lerp4(vw, lerp4(vv, l0, l1), lerp4(vv, l2, l3));
        const __m128 good = _mm_castsi128_ps(
            _mm_cmpgt_epi32(_mm_load_si128(reinterpret_cast<const __m128i*>(ok + i)), _mm_setzero_si128()));
        _mm_store_ps(out + i, _mm_and_ps(_mm_add_ps(res, _mm_setzero_ps()), good));
    }
    blendRowPlain(r, X, X1, fx, v, w, ok, out, i, m);
}
#else
inline void blendRow(const RowHashes& r, const int32_t* X, const int32_t* X1, const float* fx, float v, float w,
                     const int32_t* ok, float* out, size_t m) {
    blendRowPlain(r, X, X1, fx, v, w, ok, out, 0, m);
}
#endif

/// octaveGeneric for a chunk whose y and z are each one value, from the
/// row's tables: the same values. False (nothing written) where the tables
/// are not (yet) for these cells, or y or z is not finite.
bool octaveRow(const NoiseLattice& l, const double* x, const double* y, const double* z, double lambda, size_t m,
               const NoisePeriod& per, float* v, RowHashes& row) {
    const double vy = y[0] * lambda, vz = z[0] * lambda;
    int32_t Yc, Y1c, Zc, Z1c, good = 1;
    float fy, fz;
    splitAxis(&vy, 1, per.y, &Yc, &Y1c, &fy, &good);
    splitAxis(&vz, 1, per.z, &Zc, &Z1c, &fz, &good);
    if (!good) return false;
    if (row.lattice != &l) {
        row.state = RowTables{};
        row.lattice = &l;
    }
    const uint32_t key = uint32_t(Yc) | uint32_t(Y1c) << 8 | uint32_t(Zc) << 16 | uint32_t(Z1c) << 24;
    if (!row.state.ready(key, [&] { buildCoefficients(l, Yc, Y1c, Zc, Z1c, row); })) return false;
    uint32_t by, bz;
    std::memcpy(&by, &fy, sizeof by);
    std::memcpy(&bz, &fz, sizeof bz);
    if (!row.tyValid || by != row.tyY || bz != row.tyZ) {
        buildTy(row, fy, fz);
        row.tyValid = true;
        row.tyY = by;
        row.tyZ = bz;
    }
    alignas(64) int32_t X[kChunk], X1[kChunk], ok[kChunk];
    alignas(64) float fx[kChunk];
    alignas(64) double s[kChunk];
    for (size_t i = 0; i < m; ++i) ok[i] = 1;
    for (size_t i = 0; i < m; ++i) s[i] = x[i] * lambda;
    splitAxis(s, m, per.x, X, X1, fx, ok);
    blendRow(row, X, X1, fx, fade(fy), fade(fz), ok, v, m);
    return true;
}

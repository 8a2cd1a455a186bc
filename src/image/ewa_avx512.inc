// The EWA jobs on AVX-512: eight jobs at a time, one per lane (doubles in
// zmm, floats and ints in ymm). Each lane walks its own rows and texels as
// ewaRunScalar does, with the same operations in the same order: a lane
// whose row is used up fetches its next non-empty row while the others
// wait, then every lane takes one texel step (gathers for the weight and
// the channels). Built for x86-64-v4 and chosen with it (core/isa.h).

#include <immintrin.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "image/ewa.h"

namespace texbake {
namespace TEXBAKE_KERNEL_NS {

namespace {

/// i mod size in [0, size) for every lane (exact: all values are integers
/// well below 2⁵³).
inline __m256i wrapRepeat(__m256i i, __m256i size) {
    __mmask8 inside = _mm256_cmpge_epi32_mask(i, _mm256_setzero_si256()) & _mm256_cmplt_epi32_mask(i, size);
    if (inside == 0xFF) return i;
    __m512d d = _mm512_cvtepi32_pd(i), sd = _mm512_cvtepi32_pd(size);
    __m512d q = _mm512_sub_pd(d, _mm512_mul_pd(sd, _mm512_roundscale_pd(_mm512_div_pd(d, sd), _MM_FROUND_TO_NEG_INF |
                                                                                             _MM_FROUND_NO_EXC)));
    q = _mm512_mask_add_pd(q, _mm512_cmp_pd_mask(q, _mm512_setzero_pd(), _CMP_LT_OQ), q, sd);
    q = _mm512_mask_sub_pd(q, _mm512_cmp_pd_mask(q, sd, _CMP_GE_OQ), q, sd);
    return _mm256_mask_blend_epi32(inside, _mm512_cvtpd_epi32(q), i);
}

inline __m256i clampInt(__m256i i, __m256i size) {
    return _mm256_max_epi32(_mm256_min_epi32(i, _mm256_sub_epi32(size, _mm256_set1_epi32(1))), _mm256_setzero_si256());
}

/// Eight jobs in the lanes: the constants of their ellipses and each lane's
/// walk (current row, next row, sums). Two groups are stepped in turn so
/// that one's loads and square roots overlap the other's.
template <int NC>
struct Group {
    int m;
    Wrap wrap;
    __m512d vx, vy, vA, vB, vC, vInv2A, fourA, ddr;
    __m512i vBase, vRowBytes;
    __m256i vT1, vW, vH;
    __m256 vref[NC];
    const float* table;
    __mmask8 alive, have = 0, nOk = 0, nDone = 0;
    __m256i it, is, s1, xi, visited, nS0, nS1, nX0;
    __m512i rowStart, addr, nStart, nAddr;
    __m512d q, dq, nQ, nDq;
    __m256 sum[NC], wsum;

    Group(const EwaJob* jobs, int count) : m(count) {
        // Each field of the eight jobs gathered straight into its register
        // (idle lanes repeat the last job, masked off): writing the lanes one
        // at a time and loading them whole would stall on the stores.
        const __m256i lane = _mm256_min_epi32(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7), _mm256_set1_epi32(m - 1));
        const __m256i vOff = _mm256_mullo_epi32(lane, _mm256_set1_epi32(int(sizeof(EwaJob))));
        const char* base = reinterpret_cast<const char*>(jobs);
        auto doubles = [&](size_t field) { return _mm512_i32gather_pd(vOff, base + field, 1); };
        auto ints = [&](size_t field) {
            return _mm256_i32gather_epi32(reinterpret_cast<const int*>(base + field), vOff, 1);
        };
        vx = doubles(offsetof(EwaJob, x));
        vy = doubles(offsetof(EwaJob, y));
        vA = doubles(offsetof(EwaJob, A));
        vB = doubles(offsetof(EwaJob, B));
        vC = doubles(offsetof(EwaJob, C));
        vInv2A = doubles(offsetof(EwaJob, inv2A));
        vBase = _mm512_i32gather_epi64(vOff, base + offsetof(EwaJob, texels), 1);
        vT1 = ints(offsetof(EwaJob, t1));
        vW = ints(offsetof(EwaJob, w));
        vH = ints(offsetof(EwaJob, h));
        // w · NC · sizeof(float): below 2³¹ (a level's row), so in 32 bits.
        vRowBytes = _mm512_cvtepi32_epi64(_mm256_mullo_epi32(vW, _mm256_set1_epi32(NC * int(sizeof(float)))));
        for (int k = 0; k < NC; ++k)
            vref[k] = _mm256_i32gather_ps(
                reinterpret_cast<const float*>(base + offsetof(EwaJob, ref) + k * sizeof(float)), vOff, 1);
        wrap = jobs[0].wrap;
        fourA = _mm512_mul_pd(_mm512_set1_pd(4), vA);
        ddr = _mm512_mul_pd(_mm512_set1_pd(2), vA);
        table = ewaWeightTable();
        const __m256i zeroI = _mm256_setzero_si256();
        alive = __mmask8((1u << m) - 1);
        it = _mm256_sub_epi32(ints(offsetof(EwaJob, t0)), _mm256_set1_epi32(1));
        is = s1 = xi = visited = nS0 = nS1 = nX0 = zeroI;
        rowStart = addr = nStart = nAddr = vBase;
        q = dq = nQ = nDq = _mm512_setzero_pd();
        for (int k = 0; k < NC; ++k) sum[k] = _mm256_setzero_ps();
        wsum = _mm256_setzero_ps();
        nextRow(alive);
    }

    /// The row after `it` for the lanes in mrow: each lane keeps its next
    /// row ready, worked out while the texels are summed, off the path the
    /// sums wait on. nOk: the next row has texels; nDone: there is none.
    void nextRow(__mmask8 mrow) {
        const __m512d one = _mm512_set1_pd(1), two = _mm512_set1_pd(2), signBit = _mm512_set1_pd(-0.0);
        const __m256i oneI = _mm256_set1_epi32(1), zeroI = _mm256_setzero_si256();
        const __m512i stepBytes = _mm512_set1_epi64(NC * int64_t(sizeof(float)));
        it = _mm256_mask_add_epi32(it, mrow, it, oneI);
        const __mmask8 done = mrow & _mm256_cmpgt_epi32_mask(it, vT1);
        nDone |= done;
        const __mmask8 fetch = mrow & __mmask8(~done);
        __m512d tt = _mm512_sub_pd(_mm512_cvtepi32_pd(it), vy);
        __m512d bq = _mm512_mul_pd(vB, tt), c = _mm512_mul_pd(_mm512_mul_pd(vC, tt), tt);
        __m512d disc = _mm512_sub_pd(_mm512_mul_pd(bq, bq), _mm512_mul_pd(fourA, _mm512_sub_pd(c, one)));
        __mmask8 ok = fetch & _mm512_cmp_pd_mask(disc, _mm512_setzero_pd(), _CMP_GE_OQ);
        if (wrap == Wrap::Black) ok &= _mm256_cmpge_epi32_mask(it, zeroI) & _mm256_cmplt_epi32_mask(it, vH);
        __m512d root = _mm512_sqrt_pd(_mm512_max_pd(disc, _mm512_setzero_pd()));
        __m512d negB = _mm512_xor_pd(bq, signBit);
        __m512d lo = _mm512_add_pd(vx, _mm512_mul_pd(_mm512_sub_pd(negB, root), vInv2A));
        __m512d hi = _mm512_add_pd(vx, _mm512_mul_pd(_mm512_add_pd(negB, root), vInv2A));
        __m256i s0i = _mm512_cvtpd_epi32(_mm512_roundscale_pd(lo, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC));
        __m256i s1i = _mm512_cvtpd_epi32(_mm512_roundscale_pd(hi, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC));
        if (wrap == Wrap::Black) {
            s0i = _mm256_max_epi32(s0i, zeroI);
            s1i = _mm256_min_epi32(s1i, _mm256_sub_epi32(vW, oneI));
        }
        ok &= _mm256_cmple_epi32_mask(s0i, s1i);
        __m256i row = wrap == Wrap::Repeat ? wrapRepeat(it, vH) : clampInt(it, vH);
        __m512i start = _mm512_add_epi64(vBase, _mm512_mul_epu32(_mm512_cvtepu32_epi64(row), vRowBytes));
        __m512d ss = _mm512_sub_pd(_mm512_cvtepi32_pd(s0i), vx);
        __m512d q0 = _mm512_add_pd(_mm512_mul_pd(_mm512_add_pd(_mm512_mul_pd(vA, ss), bq), ss), c);
        __m512d dq0 = _mm512_add_pd(_mm512_mul_pd(vA, _mm512_add_pd(_mm512_mul_pd(two, ss), one)), bq);
        __m256i x0 = wrap == Wrap::Repeat ? wrapRepeat(s0i, vW) : clampInt(s0i, vW);
        nS0 = _mm256_mask_blend_epi32(ok, nS0, s0i);
        nS1 = _mm256_mask_blend_epi32(ok, nS1, s1i);
        nX0 = _mm256_mask_blend_epi32(ok, nX0, x0);
        nStart = _mm512_mask_blend_epi64(ok, nStart, start);
        nAddr = _mm512_mask_blend_epi64(ok, nAddr, _mm512_add_epi64(start, _mm512_mul_epu32(_mm512_cvtepu32_epi64(x0),
                                                                                           stepBytes)));
        nQ = _mm512_mask_blend_pd(ok, nQ, q0);
        nDq = _mm512_mask_blend_pd(ok, nDq, dq0);
        nOk = __mmask8((nOk & ~mrow) | ok);
    }

    /// One pass: lanes whose row ended switch to their next row (or, if that
    /// row is empty, wait a pass) and start on the row after; then lanes on
    /// a row take one texel. No branch depends on one lane's geometry.
    void pass() {
        const __m256i oneI = _mm256_set1_epi32(1), zeroI = _mm256_setzero_si256();
        const __m512i stepBytes = _mm512_set1_epi64(NC * int64_t(sizeof(float)));
        const __mmask8 need = alive & __mmask8(~have);
        const __mmask8 take = need & nOk;
        alive &= __mmask8(~(need & nDone & __mmask8(~nOk)));
        is = _mm256_mask_blend_epi32(take, is, nS0);
        s1 = _mm256_mask_blend_epi32(take, s1, nS1);
        xi = _mm256_mask_blend_epi32(take, xi, nX0);
        rowStart = _mm512_mask_blend_epi64(take, rowStart, nStart);
        addr = _mm512_mask_blend_epi64(take, addr, nAddr);
        q = _mm512_mask_blend_pd(take, q, nQ);
        dq = _mm512_mask_blend_pd(take, dq, nDq);
        have |= take;
        const __mmask8 refill = need & alive & __mmask8(~nDone);
        nOk &= __mmask8(~take);
        if (refill) nextRow(refill);
        // One texel for every lane on a row. xi is the texel's column (the
        // wrapped one for repeat, the clamped one for clamp).
        const __mmask8 step = have & alive;
        __m256 r2 = _mm512_cvtpd_ps(q);
        const __mmask8 in = step & _mm256_cmp_ps_mask(r2, _mm256_set1_ps(1), _CMP_LT_OQ);
        __m256i idx = _mm256_cvttps_epi32(
            _mm256_mul_ps(_mm256_max_ps(r2, _mm256_setzero_ps()), _mm256_set1_ps(float(kEwaTableSize))));
        idx = _mm256_min_epi32(idx, _mm256_set1_epi32(kEwaTableSize - 1));
        __m256 wt = _mm256_mmask_i32gather_ps(_mm256_setzero_ps(), in, idx, table, 4);
        __m256 v[NC];
        if (NC == 3) {
            // Eight 3-float loads and a transpose beat three gathers. Every
            // lane's address is a valid texel (idle lanes keep their last).
            alignas(64) const float* p[8];
            _mm512_store_si512(p, addr);
            __m128 x[8];
            for (int l = 0; l < 8; ++l) x[l] = _mm_maskz_loadu_ps(0x7, p[l]);
            __m256 p0 = _mm256_insertf128_ps(_mm256_castps128_ps256(x[0]), x[4], 1);
            __m256 p1 = _mm256_insertf128_ps(_mm256_castps128_ps256(x[1]), x[5], 1);
            __m256 p2 = _mm256_insertf128_ps(_mm256_castps128_ps256(x[2]), x[6], 1);
            __m256 p3 = _mm256_insertf128_ps(_mm256_castps128_ps256(x[3]), x[7], 1);
            __m256 t0 = _mm256_unpacklo_ps(p0, p1), t1 = _mm256_unpacklo_ps(p2, p3);
            __m256 t2 = _mm256_unpackhi_ps(p0, p1), t3 = _mm256_unpackhi_ps(p2, p3);
            v[0] = _mm256_shuffle_ps(t0, t1, 0x44);
            v[NC > 1 ? 1 : 0] = _mm256_shuffle_ps(t0, t1, 0xEE);
            v[NC > 2 ? 2 : 0] = _mm256_shuffle_ps(t2, t3, 0x44);
        } else {
            for (int k = 0; k < NC; ++k) {
                __m512i at = k == 0 ? addr : _mm512_add_epi64(addr, _mm512_set1_epi64(4 * k));
                v[k] = _mm512_mask_i64gather_ps(_mm256_setzero_ps(), in, at, nullptr, 1);  // absolute addresses
            }
        }
        for (int k = 0; k < NC; ++k)
            sum[k] = _mm256_mask_add_ps(sum[k], in, sum[k], _mm256_mul_ps(wt, _mm256_sub_ps(v[k], vref[k])));
        wsum = _mm256_mask_add_ps(wsum, in, wsum, wt);
        visited = _mm256_mask_add_epi32(visited, in, visited, oneI);
        // Advance: r² by forward differences, the column (wrapping back to
        // the row's start for repeat, staying at the border for clamp).
        q = _mm512_mask_add_pd(q, step, q, dq);
        dq = _mm512_mask_add_pd(dq, step, dq, ddr);
        is = _mm256_mask_add_epi32(is, step, is, oneI);
        if (wrap == Wrap::Repeat) {
            __m256i nx = _mm256_add_epi32(xi, oneI);
            __mmask8 wrapped = _mm256_cmpeq_epi32_mask(nx, vW);
            xi = _mm256_mask_blend_epi32(step, xi, _mm256_mask_blend_epi32(wrapped, nx, zeroI));
            __m512i next = _mm512_mask_blend_epi64(wrapped, _mm512_add_epi64(addr, stepBytes), rowStart);
            addr = _mm512_mask_blend_epi64(step, addr, next);
        } else {
            // Clamp moves only between 0 and w − 1 (black never leaves the image).
            __mmask8 move = step & _mm256_cmpge_epi32_mask(is, _mm256_setzero_si256()) &
                            _mm256_cmplt_epi32_mask(is, vW) & _mm256_cmpgt_epi32_mask(is, _mm256_setzero_si256());
            xi = _mm256_mask_add_epi32(xi, move, xi, oneI);
            addr = _mm512_mask_add_epi64(addr, move, addr, stepBytes);
        }
        const __mmask8 ended = step & _mm256_cmpgt_epi32_mask(is, s1);
        have &= __mmask8(~ended);
        }

    void finish(EwaResult* results) const {
        alignas(32) float out[5][8];
        alignas(32) int32_t vis[8];
        for (int k = 0; k < NC; ++k) _mm256_store_ps(out[k], sum[k]);
        _mm256_store_ps(out[4], wsum);
        _mm256_store_si256(reinterpret_cast<__m256i*>(vis), visited);
        for (int l = 0; l < m; ++l) {
            EwaResult& r = results[l];
            for (int k = 0; k < NC; ++k) r.sum[k] = out[k][l];
            r.wsum = out[4][l];
            r.visited = vis[l];
        }
    }
};

template <int NC>
void runGroups(const EwaJob* jobs, size_t n, EwaResult* results) {
    size_t g = 0;
    for (; g + 16 <= n; g += 16) {
        Group<NC> a(jobs + g, 8), b(jobs + g + 8, 8);
        while (a.alive | b.alive) {
            if (a.alive) a.pass();
            if (b.alive) b.pass();
        }
        a.finish(results + g);
        b.finish(results + g + 8);
    }
    for (; g < n; g += 8) {
        Group<NC> a(jobs + g, int(std::min<size_t>(8, n - g)));
        while (a.alive) a.pass();
        a.finish(results + g);
    }
}

void run(const EwaJob* jobs, size_t n, EwaResult* results) {
    if (n == 0) return;
    const int nc = jobs[0].nc;  // one image per batch: every job has its channel count
    if (nc == 3) return runGroups<3>(jobs, n, results);
    if (nc == 1) return runGroups<1>(jobs, n, results);
    for (size_t i = 0; i < n; ++i) ewaRunScalar(jobs[i], results[i]);
}

}  // namespace

extern const EwaKernels kEwaKernels = {TEXBAKE_KERNEL_ISA, run};

}  // namespace TEXBAKE_KERNEL_NS
}  // namespace texbake

#include "textures/pattern.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/coverage.h"
#include "core/random.h"
#include "textures/subsample.h"

namespace texbake {

PatternNode::PatternNode(Setup s) : setup_(std::move(s)) {
    int c1 = setup_.aa == AAMode::Supersample ? setup_.sub1->rootChannels(0) : setup_.tex1.channels;
    int c2 = setup_.aa == AAMode::Supersample ? setup_.sub2->rootChannels(0) : setup_.tex2.channels;
    setChannels(std::max(c1, c2));
}

void PatternNode::eval(EvalContext& ctx, const SampleBatch& batch, Channels out) const {
    if (setup_.aa == AAMode::Supersample) return evalSupersampled(ctx, batch, out);
    Pool<std::vector<float>>::Lease w(ctx.floats());
    w->resize(batch.n);
    if (setup_.aa == AAMode::ClosedForm) filteredWeights(ctx, batch, w->data());
    else pointWeights(ctx, batch, w->data());
    ConstChannels a = ctx.rgb(setup_.tex1), b = ctx.rgb(setup_.tex2);
    for (int c = 0; c < out.count; ++c)
        for (size_t i = 0; i < batch.n; ++i) out.c[c][i] = blend(a.c[c][i], b.c[c][i], (*w)[i]);
}

void PatternNode::evalSupersampled(EvalContext& ctx, const SampleBatch& batch, Channels out) const {
    // Sub-batches hold at most ~64K sub-samples, so memory stays bounded
    // however many strata (and nested levels) there are.
    const size_t k = size_t(setup_.strata) * setup_.strata;
    const size_t chunk = std::max<size_t>(1, 65536 / k);
    if (evalInChunks(ctx, batch, out, chunk,
                     [&](const SampleBatch& part, Channels o) { evalSupersampled(ctx, part, o); }))
        return;
    Pool<SampleBatch>::Lease sub(ctx.batches());
    Pool<std::vector<float>>::Lease gauss(ctx.floats()), w(ctx.floats());
    subsampleBatch(batch, setup_.strata, setup_.salt, *sub, *gauss);
    w->resize(sub->n);
    pointWeights(ctx, *sub, w->data());
    ConstChannels a = ctx.run(*setup_.sub1, *sub);
    ConstChannels b = ctx.run(*setup_.sub2, *sub);
    if (a.count == 1) a.c[1] = a.c[2] = a.c[0];
    if (b.count == 1) b.c[1] = b.c[2] = b.c[0];
    for (int c = 0; c < out.count; ++c)
        for (size_t i = 0; i < batch.n; ++i) {
            double sum = 0, wsum = 0;
            for (size_t j = i * k; j < (i + 1) * k; ++j) {
                sum += (*gauss)[j] * blend(a.c[c][j], b.c[c][j], (*w)[j]);
                wsum += (*gauss)[j];
            }
            out.c[c][i] = float(sum / wsum);
        }
}

void sliceBatch(const SampleBatch& in, size_t start, size_t n, SampleBatch& out) {
    out.resize(n);
    forEachArray(in, out, [&](const auto& src, auto& dst) {
        std::copy(src.begin() + start, src.begin() + start + n, dst.begin());
    });
}

PatternNode::Setup patternSetup(NodeBuilder& b, const char* key1, const char* key2) {
    PatternNode::Setup s;
    s.aa = b.choiceAs<AAMode>("aamode");
    if (b.reference()) s.aa = AAMode::None;
    s.strata = b.integer("strata");
    s.salt = jitterSalt(b.pointer());
    if (s.aa == AAMode::Supersample) {
        s.sub1 = b.subprogram(key1, s.strata * s.strata);
        s.sub2 = b.subprogram(key2, s.strata * s.strata);
    } else {
        s.tex1 = b.texture(key1);
        s.tex2 = b.texture(key2);
    }
    return s;
}

namespace {

/// Sizes `out` (and `weight`) for the sub-samples of `in` and returns the
/// per-stratum part of the jitter's hash (key[j] = hash32Key(j, salt), for
/// j below the largest strata² in the batch), so that the kernels
/// (src/textures/subsample.inc, one build per instruction set) only fill
/// arrays.
template <typename StrataOf>
std::vector<uint32_t> prepare(const SampleBatch& in, StrataOf strataOf, uint32_t salt, bool jitter, SampleBatch& out,
                              std::vector<float>* weight) {
    size_t n = 0, most = 0;
    for (size_t i = 0; i < in.n; ++i) {
        const size_t m = size_t(strataOf(i));
        n += m * m;
        most = std::max(most, m);
    }
    out.resize(n);
    if (weight) weight->resize(n);
    std::vector<uint32_t> key(jitter ? most * most : 0);
    for (uint32_t j = 0; j < uint32_t(key.size()); ++j) key[j] = hash32Key(j, salt);
    return key;
}

}  // namespace

void subsampleBatch(const SampleBatch& in, int strata, uint32_t salt, SampleBatch& out, std::vector<float>& weight) {
    const std::vector<uint32_t> key = prepare(in, [strata](size_t) { return strata; }, salt, true, out, &weight);
    subsampleKernels().uniform(in, strata, key.data(), out, weight.data());
}

void subsampleBatch(const SampleBatch& in, const uint8_t* strata, uint32_t salt, bool jitter, SampleBatch& out) {
    const std::vector<uint32_t> key = prepare(in, [strata](size_t i) { return int(strata[i]); }, salt, jitter, out,
                                              nullptr);
    subsampleKernels().perSample(in, strata, jitter ? key.data() : nullptr, out);
}

uint32_t jitterSalt(const std::string& pointer) {
    uint32_t h = 0x811c9dc5u;  // FNV-1a of the node's pointer
    for (char c : pointer) h = (h ^ uint8_t(c)) * 16777619u;
    return h;
}

void copySample(const SampleBatch& in, size_t i, SampleBatch& out, size_t o) {
    forEachArray(in, out, [&](const auto& src, auto& dst) { dst[o] = src[i]; });
}

void alongSurface(const SampleBatch& b, SampleBatch& unit) {
    unit = b;
    for (size_t i = 0; i < b.n; ++i) {
        unit.dpdx.x[i] = b.dpdu.x[i];
        unit.dpdx.y[i] = b.dpdu.y[i];
        unit.dpdx.z[i] = b.dpdu.z[i];
        unit.dpdy.x[i] = b.dpdv.x[i];
        unit.dpdy.y[i] = b.dpdv.y[i];
        unit.dpdy.z[i] = b.dpdv.z[i];
        unit.dudx[i] = 1;
        unit.dvdx[i] = 0;
        unit.dudy[i] = 0;
        unit.dvdy[i] = 1;
    }
}

double filteredOddFraction(double x, double w) {
    // The integral of the odd-cell indicator from 0 to x (pbrt-v3's bumpInt).
    auto bumpInt = [](double y) {
        double h = std::floor(y / 2);
        return h + 2 * std::max(y / 2 - h - 0.5, 0.0);
    };
    if (!std::isfinite(x)) return 0.5;
    if (!(w > 1e-12)) return oddAt(x);  // zero (or NaN) width: the point value, not 0/0
    if (!std::isfinite(w) || w > 1e15) return 0.5;
    // Shift by an even integer so both ends are small and the difference exact.
    double x0 = x - w;
    double a = x0 - 2 * std::floor(x0 / 2), b = a + 2 * w;
    double f = (bumpInt(b) - bumpInt(a)) / (2 * w);
    return std::clamp(f, 0.0, 1.0);
}

double trapezoidOddFraction(double x, double a, double b) {
    double p = std::abs(a), q = std::abs(b);
    if (p < q) std::swap(p, q);
    if (!std::isfinite(x) || !(p <= 1e15)) return 0.5;  // also NaN widths
    if (!(q > 1e-12 * p)) return filteredOddFraction(x, 0.5 * p);  // one box (the point when p is 0 too)
    x -= 2 * std::floor(x / 2);  // exact; the pattern's period is 2, so x is now in [0, 2)
    const double h1 = 0.5 * (p + q), h2 = 0.5 * (p - q), pq = p * q;
    if (h1 > 32) {
        // Many cells: the second difference of G, the indicator's second
        // antiderivative (G(2k + r) = k² − k/2 + k·r + max(r − 1, 0)²/2);
        // p ≥ 32 keeps the cancellation harmless.
        auto g = [](double y) {
            const double k = std::floor(y / 2), r = y - 2 * k, e = std::max(r - 1, 0.0);
            return k * k - 0.5 * k + k * r + 0.5 * e * e;
        };
        return std::clamp((g(x + h1) - g(x + h2) - g(x - h2) + g(x - h1)) / pq, 0.0, 1.0);
    }
    // Few cells: the value at the footprint's left end, then each edge inside
    // it adds ±(the share of the trapezoid right of the edge). An odd integer
    // starts an odd cell (+), an even one ends it (−).
    auto rightOf = [&](double z) {  // 1 − the trapezoid's CDF at z
        if (z <= -h1) return 1.0;
        if (z >= h1) return 0.0;
        if (z < -h2) return 1 - (z + h1) * (z + h1) / (2 * pq);
        if (z <= h2) return 1 - (q / (2 * p) + (z + h2) / p);
        return (h1 - z) * (h1 - z) / (2 * pq);
    };
    double f = oddAt(x - h1);
    const double first = std::floor(x - h1) + 1;
    // The edges are consecutive integers, so their parity alternates: the
    // first's once (|first| ≤ 35, exact), then a flip per edge.
    double sign = first - 2 * std::floor(first / 2) == 1 ? 1 : -1;
    for (double e = first; e < x + h1; e += 1) {
        f += sign * rightOf(e - x);
        sign = -sign;
    }
    return std::clamp(f, 0.0, 1.0);
}

namespace {

/// The triangle wave T = ∫₀ˣ S (S = +1 on even cells, −1 on odd ones).
double triangleWave(double x) {
    const double r = x - 2 * fastFloor(x / 2);
    return 1 - std::abs(r - 1);  // r on [0, 1), 2 − r on [1, 2)
}

/// U = ∫₀ˣ T: a whole period of T adds 1.
double triangleIntegral(double x) {
    // With q = r − 1: r²/2 below 1 and 2r − r²/2 − 1 above are both ½ + q − q·|q|/2.
    const double k = fastFloor(x / 2), q = x - 2 * k - 1;
    return k + 0.5 + q - 0.5 * q * std::abs(q);
}

/// The mean of T − tc over s ∈ [a, b] (either order): for an interval of a
/// cell or more, U's difference; below that, T is linear on each side of the
/// one integer it may hold, so the midpoints' values weighted by length.
double triangleMean(double a, double b, double tc) {
    if (a > b) std::swap(a, b);
    const double w = b - a;
    if (w >= 1) return (triangleIntegral(b) - triangleIntegral(a)) / w - tc;
    const double k = fastFloor(b);
    if (!(k > a) || k == b) return triangleWave(0.5 * (a + b)) - tc;
    const double f = (k - a) / w;
    return f * (triangleWave(0.5 * (a + k)) - tc) + (1 - f) * (triangleWave(0.5 * (k + b)) - tc);
}

/// ∫ (T(s) − tc)·S(t) dt along the segment (s0, t0) → (s1, t1): pieces cut
/// where t crosses an integer, S constant on each.
double edgeIntegral(double s0, double t0, double s1, double t1, double tc) {
    const double ds = s1 - s0, dt = t1 - t0;
    if (dt == 0) return 0;
    const double step = dt > 0 ? 1 : -1, inv = 1 / dt;
    const double c0 = fastFloor(t0);
    double k = dt > 0 ? c0 + 1 : (c0 == t0 ? c0 - 1 : c0);  // the first integer past t0 towards t1
    // The cell the piece lies in, and S there (+1 on even cells): it flips
    // at every crossing.
    double sign = (dt > 0 ? c0 : k) - 2 * fastFloor(0.5 * (dt > 0 ? c0 : k)) == 0 ? 1 : -1;
    double sum = 0, ta = 0, sa = s0;
    while (ta < 1) {
        const double tb = std::clamp((k - t0) * inv, ta, 1.0), sb = s0 + tb * ds;
        sum += sign * triangleMean(sa, sb, tc) * (tb - ta);
        ta = tb;
        sa = sb;
        k += step;
        sign = -sign;
    }
    return dt * sum;
}

/// parallelogramCheckerFraction's integral with t the coordinate whose
/// crossings cut the edges.
double greenCheckerMean(double s, double t, double sx, double sy, double tx, double ty, double area) {
    const double tc = triangleWave(s);
    const double vs[4] = {s - 0.5 * sx - 0.5 * sy, s + 0.5 * sx - 0.5 * sy, s + 0.5 * sx + 0.5 * sy,
                          s - 0.5 * sx + 0.5 * sy};
    const double vt[4] = {t - 0.5 * tx - 0.5 * ty, t + 0.5 * tx - 0.5 * ty, t + 0.5 * tx + 0.5 * ty,
                          t - 0.5 * tx + 0.5 * ty};
    double sum = 0;
    for (int e = 0; e < 4; ++e) sum += edgeIntegral(vs[e], vt[e], vs[(e + 1) % 4], vt[(e + 1) % 4], tc);
    return sum / area;  // the mean of S(s)·S(t); the signed area undoes the walk's orientation
}

}  // namespace

double parallelogramCheckerFraction(double s, double t, double sx, double sy, double tx, double ty) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (!std::isfinite(s) || !std::isfinite(t) || !std::isfinite(sx) || !std::isfinite(sy) || !std::isfinite(tx) ||
        !std::isfinite(ty))
        return nan;
    const double crossS = std::abs(sx) + std::abs(sy), crossT = std::abs(tx) + std::abs(ty);
    if (!(std::min(crossS, crossT) <= kParallelogramMaxCrossings / 2) || !(std::max(crossS, crossT) <= 1e6))
        return nan;
    const double extent = std::max(crossS, crossT), area = sx * ty - sy * tx;
    if (!(std::abs(area) >= 1e-8 * extent * extent) || !(area != 0)) return nan;
    // Shift by even integers (exact; the pattern's period is 2 on each axis).
    s -= 2 * std::floor(s / 2);
    t -= 2 * std::floor(t / 2);
    // Symmetric in s and t: cut the edges where the fewer crossings are
    // (swapping the axes negates the signed area).
    const double m = crossT <= crossS ? greenCheckerMean(s, t, sx, sy, tx, ty, area)
                                      : greenCheckerMean(t, s, tx, ty, sx, sy, -area);
    return std::clamp(0.5 * (1 - m), 0.0, 1.0);
}

double parallelogramSolidCheckerFraction(const double p[3], const double a[3], const double b[3],
                                         const int64_t period[3]) {
    double spanA = 0, spanB = 0;  // the most cells each edge crosses along one axis
    for (int k = 0; k < 3; ++k) {
        // Beyond 2⁴⁰ a cell is under 2⁻¹² of a double's units: no faces to cut there.
        if (!(std::abs(p[k]) < 0x1p40 && std::isfinite(a[k]) && std::isfinite(b[k]))) return NAN;
        spanA = std::max(spanA, std::abs(a[k]));
        spanB = std::max(spanB, std::abs(b[k]));
    }
    // Rows along the edge that crosses more cells.
    const double* along = spanA >= spanB ? a : b;
    const double* across = spanA >= spanB ? b : a;
    const double spanAcross = std::min(spanA, spanB);
    const double needed = std::ceil(spanAcross / kSolidCheckerRowSpacing);
    if (!(needed <= kSolidCheckerMaxRows)) return NAN;
    const int rows = std::max(1, int(needed));
    double crossings = 0;
    for (int k = 0; k < 3; ++k) crossings += std::ceil(std::abs(along[k])) + 1;
    if (!(crossings <= kSolidCheckerMaxCrossings)) return NAN;
    // Along a row, coordinate k is x0[k] + u·along[k], u in [0, 1]; the row
    // is cut at every u where one of them is an integer.
    double cut[kSolidCheckerMaxCrossings + 2];
    double odd = 0;
    for (int r = 0; r < rows; ++r) {
        const double t = (r + 0.5) / rows - 0.5;
        double x0[3];
        int n = 0;
        cut[n++] = 0;
        for (int k = 0; k < 3; ++k) {
            x0[k] = p[k] + t * across[k] - 0.5 * along[k];
            if (along[k] == 0) continue;
            const double x1 = x0[k] + along[k], lo = std::min(x0[k], x1), hi = std::max(x0[k], x1);
            const double first = fastFloor(lo) + 1;
            for (int j = 0; first + j < hi && n < kSolidCheckerMaxCrossings + 1; ++j) {
                const double u = (first + j - x0[k]) / along[k];
                if (u > 0 && u < 1) cut[n++] = u;
            }
        }
        cut[n++] = 1;
        std::sort(cut, cut + n);
        double rowOdd = 0;
        for (int i = 0; i + 1 < n; ++i) {
            const double len = cut[i + 1] - cut[i];
            if (!(len > 0)) continue;
            const double u = 0.5 * (cut[i] + cut[i + 1]);
            // The piece: this stretch of the row, as wide as the row's strip.
            // Within it no axis crosses a face along the row's centre line,
            // so each axis's exact mean over the little parallelogram (the
            // trapezoid), combined as independent, is exact unless faces of
            // two axes pass through it across the strip.
            double even = 1;
            for (int k = 0; k < 3; ++k)
                even *= 1 - 2 * footprintOddFraction(x0[k] + u * along[k], len * along[k], across[k] / rows, period[k]);
            const double parity = 0.5 * (1 - even);
            rowOdd += len * parity;
        }
        odd += rowOdd;
    }
    return std::clamp(odd / rows, 0.0, 1.0);
}

double footprintOddFraction(double x, double a, double b, int64_t period) {
    if (period <= 0 || period % 2 == 0) return trapezoidOddFraction(x, a, b);
    return filteredOddFraction(x, 0.5 * (std::abs(a) + std::abs(b)), period);
}

double filteredOddFraction(double x, double w, int64_t period) {
    if (period <= 0 || period % 2 == 0) return filteredOddFraction(x, w);
    if (!std::isfinite(x)) return 0.5;
    if (!(w > 1e-12)) return oddAt(x, period);
    const double p = double(period), oddPerPeriod = double(period / 2);
    if (!std::isfinite(w) || w > 1e15) return oddPerPeriod / p;  // the mean over whole periods
    // Odd cells of [0, y): whole periods, then the cells 0 .. ⌊r⌋ of the last
    // (within one period the index is not wrapped: pbrt-v3's bumpInt).
    auto integral = [&](double y) {
        const double k = std::floor(y / p), r = y - k * p;
        const double h = std::floor(r / 2);
        return k * oddPerPeriod + h + 2 * std::max(r / 2 - h - 0.5, 0.0);
    };
    // Shift by whole periods so both ends are small and the difference exact.
    const double x0 = x - w;
    const double a = x0 - p * std::floor(x0 / p), b = a + 2 * w;
    return std::clamp((integral(b) - integral(a)) / (2 * w), 0.0, 1.0);
}

}  // namespace texbake

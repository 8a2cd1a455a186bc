#pragma once
// Pattern textures (checkerboard, dots, stripes, ...) choose between two
// textures by a pattern over texture space. They share one antialiasing
// machinery: none (point sample), closedform (the pattern box-filtered over
// the sample's footprint, then a blend), supersample (the whole subgraph
// evaluated at stratified sub-samples and Gaussian-weighted, as pbrt does).

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "graph/builder.h"
#include "core/program.h"
#include "textures/cell_span.h"  // stripeOddFraction
#include "textures/gaussian.h"  // gaussianExp
#include "textures/shared_params.h"

namespace texbake {

class PatternNode : public TextureNode {
  public:
    struct Setup {
        AAMode aa = AAMode::None;
        Input tex1, tex2;                          ///< for none and closedform
        std::shared_ptr<const Program> sub1, sub2; ///< for supersample
        int strata = 4;                            ///< sub-samples per axis
        uint32_t salt = 0;                         ///< decorrelates jitter between nodes
    };
    explicit PatternNode(Setup s);
    void eval(EvalContext& ctx, const SampleBatch& batch, Channels out) const final;

  protected:
    /// Weight of tex2 at each sample point: 0 or 1 across hard edges.
    virtual void pointWeights(EvalContext& ctx, const SampleBatch& batch, float* w) const = 0;
    /// Weight of tex2 box-filtered over each sample's footprint; patterns
    /// without a closed form leave the default (the point weight).
    virtual void filteredWeights(EvalContext& ctx, const SampleBatch& batch, float* w) const {
        pointWeights(ctx, batch, w);
    }

  private:
    void evalSupersampled(EvalContext& ctx, const SampleBatch& batch, Channels out) const;
    Setup setup_;
};

/// Reads aamode/strata and compiles tex1 and tex2 (named `key1`, `key2`)
/// the way the chosen mode needs. `reference` forces aamode none.
PatternNode::Setup patternSetup(NodeBuilder& b, const char* key1, const char* key2);

/// Splits every sample of `in` into strata² stratified, jittered sub-samples
/// over its pixel footprint (offsets in [−½, ½]² pixels along dp/dx, dp/dy),
/// with differentials shrunk by 1/strata. `weight` gets pbrt's Gaussian
/// exp(−2(dx² + dy²)) for each sub-sample.
void subsampleBatch(const SampleBatch& in, int strata, uint32_t salt, SampleBatch& out, std::vector<float>& weight);
/// The same with strata[i] strata per axis for sample i (from 1), its
/// sub-samples contiguous in sample order, and no weights; without
/// `jitter` each sub-sample sits at its stratum's centre, so the shrunk
/// footprints tile the sample's own.
void subsampleBatch(const SampleBatch& in, const uint8_t* strata, uint32_t salt, bool jitter, SampleBatch& out);

/// The seed of a node's jitter, from its JSON Pointer: nodes sample apart.
uint32_t jitterSalt(const std::string& pointer);

/// Copies samples [start, start + n) of `in` into `out`.
void sliceBatch(const SampleBatch& in, size_t start, size_t n, SampleBatch& out);

/// Copies every field of sample i of `in` into slot o of `out` (sized).
void copySample(const SampleBatch& in, size_t i, SampleBatch& out, size_t o);

/// pbrt's bump-mapping step along u and v for sample i: ½(|∂u/∂x| + |∂u/∂y|)
/// (likewise v), 0.0005 where that is 0 or not finite.
inline void bumpSteps(const SampleBatch& b, size_t i, float& du, float& dv) {
    du = 0.5f * (std::abs(b.dudx[i]) + std::abs(b.dudy[i]));
    dv = 0.5f * (std::abs(b.dvdx[i]) + std::abs(b.dvdy[i]));
    if (!(du > 0) || !std::isfinite(du)) du = 0.0005f;
    if (!(dv > 0) || !std::isfinite(dv)) dv = 0.0005f;
}

/// `b` with its pixel differentials replaced by the surface's own (∂p/∂u
/// for ∂p/∂x with ∂u/∂x = 1, ∂v/∂x = 0; ∂p/∂v likewise for y): a mapping
/// whose differentials are linear in them (Mapping::differentialsLinear)
/// then returns its coordinates' ∂/∂u and ∂/∂v, for analytic gradients.
void alongSurface(const SampleBatch& b, SampleBatch& unit);

/// Value, ∂/∂u and ∂/∂v of a float input, from its node's evalSurfaceGradient.
struct SurfaceGradient {
    Pool<std::vector<float>>::Lease value, ddu, ddv;
    SurfaceGradient(EvalContext& ctx, const Program& p, Input in, const SampleBatch& b)
        : value(ctx.floats()), ddu(ctx.floats()), ddv(ctx.floats()) {
        value->resize(b.n);
        ddu->resize(b.n);
        ddv->resize(b.n);
        p.nodeOf(in).evalSurfaceGradient(ctx, p, b, value->data(), ddu->data(), ddv->data());
    }
};

/// For nodes that expand each sample into many (sub-samples, shifted
/// points): when `batch` holds more than `chunk` samples, runs `eval` on
/// slices of at most `chunk` with `out` offset to match, and returns true;
/// otherwise returns false and the caller evaluates the batch itself.
template <typename Eval>
bool evalInChunks(EvalContext& ctx, const SampleBatch& batch, Channels out, size_t chunk, Eval&& eval) {
    if (batch.n <= chunk) return false;
    Pool<SampleBatch>::Lease part(ctx.batches());
    for (size_t start = 0; start < batch.n; start += chunk) {
        sliceBatch(batch, start, std::min(chunk, batch.n - start), *part);
        Channels o = out;
        for (int c = 0; c < o.count; ++c) o.c[c] += start;
        eval(*part, o);
    }
    return true;
}

/// Mean over [x − w, x + w] of the square wave that is 1 where ⌊x⌋ is odd —
/// the exact box-filtered 1D checker (pbrt-v3's bumpInt integral), finite for
/// every w ≥ 0 (w = 0 is the point value).
double filteredOddFraction(double x, double w);

/// ⌊x⌋, inline for |x| < 2⁶² (std::floor is a libm call on the baseline
/// instruction set); std::floor beyond that and for NaN.
inline double fastFloor(double x) {
    if (!(std::abs(x) < 4.6e18)) return std::floor(x);
    const double f = double(int64_t(x));  // truncation towards 0
    return f - double(f > x);  // arithmetic: as a branch it mispredicted (f − 0 is f, −0 too)
}


/// Weight of tex2 (where ⌊x⌋ is odd) at a point.
inline float oddAt(double x) {
    if (std::abs(x) < 4.6e18) {  // ⌊x⌋'s parity as an integer: no libm call (std::floor is one on SSE2)
        const int64_t i = int64_t(x) - (double(int64_t(x)) > x);
        return float(i & 1);
    }
    const double f = std::floor(x);  // also NaN and ±∞
    return float(f - 2 * std::floor(f / 2));
}

/// The same with the cell index taken modulo `period` (0: none): the
/// checkerboard's `period`. An even period changes nothing (the pattern
/// already repeats every 2 cells); an odd one puts two cells of one colour
/// side by side where the period wraps, so that P cells tile.
inline float oddAt(double x, int64_t period) {
    if (period <= 0) return oddAt(x);
    double f = std::floor(x), p = double(period);
    return oddAt(f - p * std::floor(f / p));
}
/// filteredOddFraction with the cell index taken modulo `period`.
double filteredOddFraction(double x, double w, int64_t period);

/// Mean of the same square wave over x + a·ξ + b·η with ξ, η uniform on
/// [−½, ½]: a 1D pattern seen through the pixel's parallelogram footprint,
/// whose projection onto the coordinate is a trapezoid (boxes of widths |a|
/// and |b| convolved). Exact for that density, finite for every input.
double trapezoidOddFraction(double x, double a, double b);

/// trapezoidOddFraction's answer where the footprint's box [x − e, x + e],
/// e = (|a| + |b|)/2, lies inside one cell: the pattern is constant over it,
/// so the mean is the cell's parity, found inline (most footprints of a bake
/// are inside one stripe); elsewhere trapezoidOddFraction itself.
namespace {  // internal linkage, as the cell_span.h helpers it calls
inline float stripeOddFraction(double x, double a, double b) {
    const CellSpan span = cellSpan(x, a, b);
    if (inCellRange(span)) {
        const int32_t i = floorIf(span.lo, true), j = floorIf(span.hi, true);
        if (i == j) return float(i & 1);
    }
    return float(trapezoidOddFraction(x, a, b));
}
}  // namespace

/// The odd-cell share along one axis of the footprint whose changes one pixel
/// over are a and b: the trapezoid's exact mean, or with an odd `period` the
/// box over the footprint's extent ½(|a| + |b|) each side (filteredOddFraction).
double footprintOddFraction(double x, double a, double b, int64_t period);

/// The checkerboard's odd share (⌊s⌋ + ⌊t⌋ odd) over the parallelogram
/// (s, t) + (sx, tx)·ξ + (sy, ty)·η, ξ, η uniform on [−½, ½]: the pixel's
/// first-order footprint, integrated exactly. With S = ±1 the cells' sign
/// (+ on even cells) and T = ∫S the triangle wave, the mean of S(s)·S(t) is
/// ∮ T(s)·S(t) dt / area by Green's theorem; each straight edge is cut where
/// t crosses an integer (S is constant between), and T's mean over each
/// piece is exact (through U = ∫T over a cell or more, else T's midpoint
/// values on either side of its one kink; T minus its value at the centre,
/// so small footprints do not cancel). The edges are cut along whichever
/// coordinate the footprint crosses fewer cells of. NaN, for the caller's
/// fallback, where this is not exact to ~1e-8: a non-finite input, a
/// near-degenerate footprint (area below 1e-8 of its extent squared), one
/// spanning more than kParallelogramMaxCrossings / 2 cells along both
/// coordinates or more than 10⁶ along either. (The cap bounds the cost: on
/// the bench's receding plane, 8 gave the lowest RMSE of 4, 8, 16 and 64
/// and 10–15% less time than 64; beyond it the fallback's blur is near the
/// truth's ½ anyway.)
double parallelogramCheckerFraction(double s, double t, double sx, double sy, double tx, double ty);
constexpr double kParallelogramMaxCrossings = 8;

/// The solid checkerboard's odd share (⌊x⌋ + ⌊y⌋ + ⌊z⌋ odd, each index
/// modulo its period if it has one) over the parallelogram p + a·ξ + b·η,
/// ξ, η uniform on [−½, ½], in rows: rows parallel to the edge that crosses
/// more cells, at the midpoints of equal strips across the other edge — as
/// many as put them at most kSolidCheckerRowSpacing cells apart along every
/// axis, at most kSolidCheckerMaxRows. Each row is cut where its centre line
/// crosses a face of any axis; each piece (that stretch, as wide as the
/// strip) takes each axis's exact mean over it (trapezoidOddFraction),
/// combined as independent — exact unless faces of two axes cross the piece
/// across its strip. So a segment footprint is exact, and the error shrinks
/// with the strips. (On the bench's solid-checker tunnel 2, 4 and 8 rows gave
/// RMSE 0.0069, 0.0061, 0.0054 at about the same time; midpoint parities
/// instead of the pieces' means, 0.0079 with 4.) NaN, for the caller's
/// fallback: a non-finite input or a coordinate beyond 2⁴⁰, a row crossing
/// more than kSolidCheckerMaxCrossings cell faces, or more rows needed than
/// allowed.
double parallelogramSolidCheckerFraction(const double p[3], const double a[3], const double b[3],
                                         const int64_t period[3]);
constexpr double kSolidCheckerRowSpacing = 0.125;
constexpr int kSolidCheckerMaxRows = 8;
constexpr int kSolidCheckerMaxCrossings = 16;

}  // namespace texbake

// antialias: the mean of a whole subgraph over each pixel, by stratified
// supersampling, for what no closed form inside can average (a ramp or remap
// of noise, a product of patterns, any nonlinear chain). Each pixel takes
// m × m sub-samples, one per stratum of the pixel, and their plain mean —
// the estimator `render --reference` uses. `inside: filter` keeps the nodes
// inside as they are and puts each sub-sample at its stratum's centre with
// a footprint 1/m as wide, so the strata's footprints tile the pixel's and
// the closed forms inside integrate it piece by piece; `inside: point`
// point-samples every node inside (as the reference does) at a jittered
// position in each stratum. m is `strata`, or with `feature` > 0
// ⌈e / feature⌉ clamped to [1, strata], e the longest edge of the pixel's
// footprint in the mapping's coordinates; with `threshold` > 0 a first look
// at 2 × 2 decides, and only pixels whose four values differ by more than it
// take their m × m. With m = 1 the subgraph sees the sample itself, unmoved:
// where every pixel is finer than `feature` no bit of the input changes.

#include <algorithm>
#include <cmath>

#include "graph/builder.h"
#include "textures/pattern.h"  // subsampleBatch, evalInChunks, jitterSalt

namespace texbake {

namespace {

/// The most sub-samples one run of the subgraph holds, as supersampling.
constexpr size_t kMaxSubSamples = 65536;

enum class Inside { Filter, Point };

class AntialiasNode final : public TextureNode {
  public:
    AntialiasNode(std::shared_ptr<const Program> sub, std::shared_ptr<const Mapping> m, int strata, double feature,
                  double threshold, bool jitter, uint32_t salt)
        : sub_(std::move(sub)), mapping_(std::move(m)), strata_(strata), feature_(feature), threshold_(threshold),
          jitter_(jitter), salt_(salt) {
        setChannels(sub_->rootChannels(0));
    }

    void eval(EvalContext& ctx, const SampleBatch& batch, Channels out) const override {
        const size_t worst = size_t(strata_) * strata_;
        if (evalInChunks(ctx, batch, out, std::max<size_t>(1, kMaxSubSamples / worst),
                         [&](const SampleBatch& part, Channels o) { eval(ctx, part, o); }))
            return;
        const size_t n = batch.n;
        Workspace& w = ctx.workspace<Workspace>();
        w.target.resize(n);
        strataPerSample(ctx, batch, w.target.data());
        if (!(threshold_ > 0)) return meanOver(ctx, batch, w.target.data(), out, nullptr);
        // A first look at 2 × 2; strata × strata only where it sees the
        // input change by more than the threshold.
        w.first.resize(n);
        for (size_t i = 0; i < n; ++i) w.first[i] = std::min<uint8_t>(w.target[i], 2);
        Pool<std::vector<float>>::Lease span(ctx.floats());
        span->resize(n);
        meanOver(ctx, batch, w.first.data(), out, span->data());
        w.refine.clear();
        for (size_t i = 0; i < n; ++i)
            if (w.target[i] > w.first[i] && !((*span)[i] <= threshold_)) w.refine.push_back(uint32_t(i));
        if (w.refine.empty()) return;
        const size_t r = w.refine.size();
        Pool<SampleBatch>::Lease few(ctx.batches());
        few->resize(r);
        w.few.resize(r);
        for (size_t j = 0; j < r; ++j) {
            copySample(batch, w.refine[j], *few, j);
            w.few[j] = w.target[w.refine[j]];
        }
        Pool<std::vector<float>>::Lease c0(ctx.floats()), c1(ctx.floats()), c2(ctx.floats());
        for (auto* c : {&*c0, &*c1, &*c2}) c->resize(r);
        Channels fine{{c0->data(), c1->data(), c2->data()}, out.count};
        meanOver(ctx, *few, w.few.data(), fine, nullptr);
        for (int c = 0; c < out.count; ++c)
            for (size_t j = 0; j < r; ++j) out.c[c][w.refine[j]] = fine.c[c][j];
    }

  private:
    /// This thread's per-sample counts, kept from batch to batch.
    struct Workspace {
        std::vector<uint8_t> target, first, few;  ///< strata: wanted, first look, of the refined
        std::vector<uint32_t> refine;             ///< the samples refined
    };

    /// Each sample's mean over strata[i]² sub-samples into `out`; with
    /// `span`, also the largest change between them (over the channels).
    void meanOver(EvalContext& ctx, const SampleBatch& batch, const uint8_t* m, Channels out, float* span) const {
        const size_t n = batch.n;
        // A single stratum is the sample itself: unmoved, its footprint whole.
        if (std::all_of(m, m + n, [](uint8_t k) { return k == 1; })) {
            ConstChannels v = ctx.run(*sub_, batch);
            for (int c = 0; c < out.count; ++c) std::copy_n(v.c[v.count == 1 ? 0 : c], n, out.c[c]);
            if (span) std::fill_n(span, n, 0.0f);
            return;
        }
        Pool<SampleBatch>::Lease sub(ctx.batches());
        subsampleBatch(batch, m, salt_, jitter_, *sub);
        for (size_t i = 0, o = 0; i < n; o += size_t(m[i]) * m[i], ++i)
            if (m[i] == 1) copySample(batch, i, *sub, o);
        ConstChannels v = ctx.run(*sub_, *sub);
        if (span) std::fill_n(span, n, 0.0f);
        for (int c = 0; c < out.count; ++c) {
            const float* src = v.c[v.count == 1 ? 0 : c];
            for (size_t i = 0, o = 0; i < n; ++i) {
                const size_t k = size_t(m[i]) * m[i];
                if (k == 1) {
                    out.c[c][i] = src[o++];
                    continue;
                }
                double sum = 0;
                float lo = src[o], hi = src[o];
                for (const size_t end = o + k; o < end; ++o) {
                    sum += src[o];
                    lo = std::min(lo, src[o]);
                    hi = std::max(hi, src[o]);
                }
                out.c[c][i] = float(sum / double(k));
                // NaN-safe: a NaN among them (hi − lo NaN) counts as a change.
                if (span) span[i] = std::isnan(hi - lo) || hi - lo > span[i] ? hi - lo : span[i];
            }
        }
    }

    /// m for each sample: `strata`, or from the footprint against `feature`;
    /// 1 where the ray missed or the differentials are not finite (there
    /// the sub-sample positions would not be either).
    void strataPerSample(EvalContext& ctx, const SampleBatch& b, uint8_t* m) const {
        const size_t n = b.n;
        auto finiteFootprint = [&](size_t i) {
            return std::isfinite(b.dpdx.x[i] + b.dpdx.y[i] + b.dpdx.z[i] + b.dpdy.x[i] + b.dpdy.y[i] + b.dpdy.z[i] +
                                 b.dudx[i] + b.dudy[i] + b.dvdx[i] + b.dvdy[i]);
        };
        if (!(feature_ > 0)) {
            for (size_t i = 0; i < n; ++i) m[i] = b.hit[i] && finiteFootprint(i) ? uint8_t(strata_) : 1;
            return;
        }
        auto count = [&](size_t i, double extent) {
            if (!b.hit[i] || !finiteFootprint(i)) return uint8_t(1);
            // Not finite (an overflowing mapping) or beyond strata: strata.
            const double r = std::ceil(extent / feature_);
            return uint8_t(r >= 1 ? (r < strata_ ? r : strata_) : 1);
        };
        if (mapping_->is3D()) {
            Pool<TexCoord3D>::Lease tc(ctx.coords3D());
            tc->resize(n);
            mapping_->map3D(b, *tc);
            for (size_t i = 0; i < n; ++i) {
                const double ex = std::hypot(tc->dpdx.x[i], tc->dpdx.y[i], tc->dpdx.z[i]);
                const double ey = std::hypot(tc->dpdy.x[i], tc->dpdy.y[i], tc->dpdy.z[i]);
                m[i] = count(i, std::isnan(ex + ey) ? HUGE_VAL : std::max(ex, ey));
            }
        } else {
            Pool<TexCoord2D>::Lease tc(ctx.coords2D());
            tc->resize(n);
            mapping_->map2D(b, *tc);
            for (size_t i = 0; i < n; ++i) {
                const double ex = std::hypot(double(tc->dsdx[i]), double(tc->dtdx[i]));
                const double ey = std::hypot(double(tc->dsdy[i]), double(tc->dtdy[i]));
                m[i] = count(i, std::isnan(ex + ey) ? HUGE_VAL : std::max(ex, ey));
            }
        }
    }

    std::shared_ptr<const Program> sub_;
    std::shared_ptr<const Mapping> mapping_;
    int strata_;
    double feature_;
    double threshold_;
    bool jitter_;
    uint32_t salt_;
};

/// `render --reference` samples every pixel itself: the input, as it is.
class PassNode final : public TextureNode {
  public:
    explicit PassNode(Input in) : in_(in) { setChannels(in.channels); }
    void eval(EvalContext& ctx, const SampleBatch& batch, Channels out) const override {
        ConstChannels v = ctx.in(in_);
        for (int c = 0; c < out.count; ++c) std::copy_n(v.c[c], batch.n, out.c[c]);
    }

  private:
    Input in_;
};

}  // namespace

void registerAntialias(Registry& r) {
    using K = ParamKind;
    ParamSpec strata = ParamSpec{"strata", K::Int, 4,
                     "the most sub-samples per axis a pixel takes (strata² in all; 1: the input unchanged)"}.within(1, 16);
    ParamSpec feature = ParamSpec{"feature", K::Float, 0,
                      "the size of the input's finest detail in the mapping's coordinates: a pixel whose footprint's "
                      "longest edge is e takes ⌈e / feature⌉ (at most strata) sub-samples per axis; 0: every pixel "
                      "takes strata"}.atLeast(0);
    ParamSpec threshold = ParamSpec{"threshold", K::Float, 0,
                        "> 0: each pixel first takes 2 × 2 sub-samples, and all its strata only where those differ by "
                        "more than this (in any channel); 0: no first look"}.atLeast(0);
    NodeType t{"antialias", false,
               "the mean of a whole subgraph over each pixel: tex at m × m stratified, jittered sub-samples, each "
               "with a footprint 1/m as wide (closed forms inside filter over it), m from the footprint against "
               "feature; for products, sums and nonlinear nodes that no closed form inside can average",
               "as tex",
               {ParamSpec{"tex", K::Texture, nullptr, "the subgraph to average (a node, inline node or literal)"}.needed(),
                strata,
                feature,
                threshold,
                enumParam<Inside>("inside", "filter",
                                  "filter: the nodes inside antialias as they say, over a stratum's footprint, each "
                                  "sub-sample at its stratum's centre (the strata tile the pixel); point: every node "
                                  "inside point-sampled (as render --reference), each sub-sample jittered in its "
                                  "stratum — for ramps, remaps and products of noise or patterns, where a filtered "
                                  "value inside is not the value to average",
                                  {{"filter", Inside::Filter}, {"point", Inside::Point}}),
                {"mapping", K::Mapping, nullptr, "2D or 3D mapping feature is measured in (default: uv)"}},
               [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
                   auto mapping = b.mappingAny();
                   const int strata = b.integer("strata");
                   const bool point = b.choiceAs<Inside>("inside") == Inside::Point;
                   // The reference samples every pixel itself; one stratum
                   // filtered inside is the input as it is.
                   if (b.reference() || (strata == 1 && !point)) return std::make_unique<PassNode>(b.texture("tex"));
                   return std::make_unique<AntialiasNode>(b.subprogram("tex", strata * strata, point),
                                                          std::move(mapping), strata, b.number("feature"),
                                                          b.number("threshold"), point, jitterSalt(b.pointer()));
               }};
    r.add(t);
}

}  // namespace texbake

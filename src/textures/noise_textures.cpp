// The noise-driven textures: noise, fbm, wrinkled (turbulence), windy, marble.

#include <cmath>
#include <initializer_list>

#include "core/spacing.h"
#include "graph/builder.h"
#include "noise/fbm.h"
#include "textures/pattern.h"
#include "mappings/mapping.h"
#include "textures/shared_params.h"

namespace texbake {

namespace {

/// Reads the parameters every noise-driven node shares.
OctaveSettings octaveSettings(NodeBuilder& b) {
    OctaveSettings s;
    s.lattice = &latticeOf(b);
    const OctaveAA aa = b.choiceAs<OctaveAA>("aamode");
    s.clamp = aa == OctaveAA::Clamp && !b.reference();
    s.filter = aa == OctaveAA::Filter && !b.reference();
    // pbrt's turbulence substitutes 0.2 for the clamped octaves; match it
    // for the pbrt variant, use the measured mean for Perlin's.
    s.absMean = s.lattice->variant == NoiseVariant::Pbrt ? 0.2f : kAbsNoiseMean;
    s.period = periodOf(b);
    return s;
}

class OctaveNode : public TextureNode {
  public:
    OctaveNode(std::shared_ptr<const Mapping> m, OctaveSettings s) : mapping_(std::move(m)), s_(s) {}

  protected:
    /// One octave sum the node needs: out = octaveSum(*s, mapping(b), scale).
    struct SumJob {
        const OctaveSettings* s;
        double scale;
        float* out;
    };
    /// Every job's sum over the batch: with a solid mapping fused into each
    /// (the same bits, no coordinate arrays), any other mapping's map3D once
    /// for all of them.
    void mappedOctaveSums(EvalContext& ctx, const SampleBatch& b, std::initializer_list<SumJob> jobs) const {
        OctaveScratch& w = ctx.workspace<OctaveScratch>();
        const Transform* m = s_.filter ? nullptr : mapping_->affine3D();  // the filter takes mapped coordinates
        // The first sum's octave counts are the node's (render --stats, probe);
        // the filter averages fine octaves instead of counting them.
        bool first = true;
        auto tally = [&](const SumJob& j) {
            if (first && !j.s->filter) ctx.tallyOctaves(this, j.s->maxOctaves, w.n.data(), b.n);
            first = false;
        };
        if (m) {
            for (const SumJob& j : jobs) {
                octaveSumAffine(*j.s, *m, b, j.scale, j.out, w);
                tally(j);
            }
            return;
        }
        Pool<TexCoord3D>::Lease tc(ctx.coords3D());
        mapping_->map3D(b, *tc);
        if (s_.filter) footprintsAtLeastSpacing(*tc, b.n);  // the filter's footprints (core/spacing.h)
        for (const SumJob& j : jobs) {
            octaveSum(*j.s, *tc, j.scale, j.out, b.n, w);
            tally(j);
        }
    }

    /// The mapping's fields, less its differentials' when the octave count
    /// is not clamped by the footprint (aamode none, --reference): every
    /// sample then has every octave and the point alone is used (a mapped
    /// point reads none of the differentials in any mapping).
    unsigned mappingReads() const {
        const unsigned all = mapping_->reads();
        return s_.clamp || s_.filter ? all : all & ~unsigned(kFieldDpdxy | kFieldDuvdxy);
    }

    std::shared_ptr<const Mapping> mapping_;
    OctaveSettings s_;
};

/// noise, fbm and wrinkled: one octave sum of the mapped point.
class FBmNode final : public OctaveNode {
  public:
    using OctaveNode::OctaveNode;
    unsigned reads() const override { return mappingReads(); }
    void eval(EvalContext& ctx, const SampleBatch& b, Channels out) const override {
        mappedOctaveSums(ctx, b, {{&s_, 1.0, out.c[0]}});
    }
    bool hasSurfaceGradient(const Program&) const override { return mapping_->differentialsLinear() && !s_.filter; }
    void evalSurfaceGradient(EvalContext& ctx, const Program&, const SampleBatch& b, float* value, float* ddu,
                             float* ddv) const override {
        Pool<TexCoord3D>::Lease tc(ctx.coords3D());
        mapping_->map3D(b, *tc);
        OctaveScratch& w = ctx.workspace<OctaveScratch>();
        octaveSum(s_, *tc, 1.0, value, b.n, w);  // the value eval gives, to the bit
        // The texture point's ∂/∂u and ∂/∂v, from the mapping's Jacobian.
        Pool<SampleBatch>::Lease unit(ctx.batches());
        alongSurface(b, *unit);
        Pool<TexCoord3D>::Lease along(ctx.coords3D());
        mapping_->map3D(*unit, *along);
        octaveSumGradient(s_, *tc, 1.0, *along, ddu, ddv, b.n);
    }
};

/// pbrt's windy waves: |FBm(0.1 p, 3 octaves)| (wind strength) × FBm(p, 6 octaves) (wave height).
class WindyNode final : public OctaveNode {
  public:
    WindyNode(std::shared_ptr<const Mapping> m, OctaveSettings s) : OctaveNode(std::move(m), s) {
        s_.omega = 0.5f;
        wind_ = s_;
        wind_.maxOctaves = 3;
        // The wind is FBm of 0.1·p: its lattice repeats after a tenth as many
        // cells (the builder checks the period is a multiple of 10).
        wind_.period = {s_.period.x / 10, s_.period.y / 10, s_.period.z / 10};
        s_.maxOctaves = 6;
    }
    unsigned reads() const override { return mappingReads(); }
    void eval(EvalContext& ctx, const SampleBatch& b, Channels out) const override {
        Pool<std::vector<float>>::Lease strength(ctx.floats());
        strength->resize(b.n);
        mappedOctaveSums(ctx, b, {{&wind_, 0.1, strength->data()}, {&s_, 1.0, out.c[0]}});
        for (size_t i = 0; i < b.n; ++i) out.c[0][i] *= std::abs((*strength)[i]);
    }

  private:
    OctaveSettings wind_;
};

/// pbrt's marble colour spline at phase m: t = ½ + ½ sin m through a cubic
/// Bézier over nine colours. pbrt-v3 clamps the segment index wrongly (#252)
/// and can read past the control points at t = 1; here the index is clamped
/// to the last segment.
inline void marbleColour(double m, float rgb[3]) {
    static const float c[9][3] = {{.58f, .58f, .6f}, {.58f, .58f, .6f}, {.58f, .58f, .6f},
                                  {.5f, .5f, .5f},   {.6f, .59f, .58f}, {.58f, .58f, .6f},
                                  {.58f, .58f, .6f}, {.2f, .2f, .33f},  {.58f, .58f, .6f}};
    const int nSeg = 9 - 3;
    float t = float(0.5 + 0.5 * std::sin(m));
    if (!(t == t)) t = 0.5f;
    // t ≥ 0 (sin ≥ −1), so the conversion's truncation is ⌊t·nSeg⌋ (std::floor
    // is a libm call on the baseline instruction set).
    int first = std::clamp(int(t * nSeg), 0, nSeg - 1);
    float u = t * nSeg - first;
    for (int k = 0; k < 3; ++k) {
        // de Casteljau on the four control points of the segment.
        float c0 = c[first][k], c1 = c[first + 1][k], c2 = c[first + 2][k], c3 = c[first + 3][k];
        float s0 = (1 - u) * c0 + u * c1, s1 = (1 - u) * c1 + u * c2, s2 = (1 - u) * c2 + u * c3;
        s0 = (1 - u) * s0 + u * s1;
        s1 = (1 - u) * s1 + u * s2;
        rgb[k] = 1.5f * ((1 - u) * s0 + u * s1);
    }
}

/// pbrt's marble: the colour spline at scale·p.y + variation·FBm(scale·p).
/// Adaptive (aamode "adaptive"): each pixel the mean of an nx × ny midpoint
/// grid over its footprint (at most 4 × 4), each point an unclamped point
/// sample (a pixel over which the phase hardly changes is one point, at its
/// centre), n from the phase's change across the pixel (see strata()).
class MarbleNode final : public OctaveNode {
  public:
    MarbleNode(std::shared_ptr<const Mapping> m, OctaveSettings s, double scale, double variation, bool adaptive)
        : OctaveNode(std::move(m), s), scale_(scale), variation_(variation), adaptive_(adaptive) {
        setChannels(3);
    }
    void eval(EvalContext& ctx, const SampleBatch& b, Channels out) const override {
        Pool<TexCoord3D>::Lease tc(ctx.coords3D());
        mapping_->map3D(b, *tc);
        Pool<std::vector<float>>::Lease f(ctx.floats());
        OctaveScratch& w = ctx.workspace<OctaveScratch>();
        if (!adaptive_) {
            f->resize(b.n);
            octaveSum(s_, *tc, scale_, f->data(), b.n, w);
            for (size_t i = 0; i < b.n; ++i) {
                float rgb[3];
                marbleColour(scale_ * tc->p.y[i] + variation_ * (*f)[i], rgb);
                for (int k = 0; k < 3; ++k) out.c[k][i] = rgb[k];
            }
            return;
        }
        // Each sample's grid, then every grid point as a sample of its own.
        Pool<std::vector<float>>::Lease grid(ctx.floats());
        grid->resize(2 * b.n);
        size_t total = 0;
        for (size_t i = 0; i < b.n; ++i) {
            strata(*tc, i, (*grid)[2 * i], (*grid)[2 * i + 1]);
            total += size_t((*grid)[2 * i]) * size_t((*grid)[2 * i + 1]);
        }
        Pool<TexCoord3D>::Lease sub(ctx.coords3D());
        sub->resize(total);
        for (size_t i = 0, o = 0; i < b.n; ++i) {
            const int nx = int((*grid)[2 * i]), ny = int((*grid)[2 * i + 1]);
            // Every point's footprint: the pixel's edges over the grid's sides.
            const float ax = tc->dpdx.x[i] / float(nx), ay = tc->dpdx.y[i] / float(nx), az = tc->dpdx.z[i] / float(nx);
            const float bx = tc->dpdy.x[i] / float(ny), by = tc->dpdy.y[i] / float(ny), bz = tc->dpdy.z[i] / float(ny);
            for (int y = 0; y < ny; ++y)
                for (int x = 0; x < nx; ++x, ++o) {
                    // A one-point axis adds nothing (not 0 × a non-finite edge).
                    const double sx = nx > 1 ? (x + 0.5) / nx - 0.5 : 0.0, sy = ny > 1 ? (y + 0.5) / ny - 0.5 : 0.0;
                    sub->p.x[o] = tc->p.x[i] + (nx > 1 ? sx * tc->dpdx.x[i] : 0.0) + (ny > 1 ? sy * tc->dpdy.x[i] : 0.0);
                    sub->p.y[o] = tc->p.y[i] + (nx > 1 ? sx * tc->dpdx.y[i] : 0.0) + (ny > 1 ? sy * tc->dpdy.y[i] : 0.0);
                    sub->p.z[o] = tc->p.z[i] + (nx > 1 ? sx * tc->dpdx.z[i] : 0.0) + (ny > 1 ? sy * tc->dpdy.z[i] : 0.0);
                    sub->dpdx.x[o] = ax;
                    sub->dpdx.y[o] = ay;
                    sub->dpdx.z[o] = az;
                    sub->dpdy.x[o] = bx;
                    sub->dpdy.y[o] = by;
                    sub->dpdy.z[o] = bz;
                }
        }
        f->resize(total);
        octaveSum(s_, *sub, scale_, f->data(), total, w);  // unclamped point samples: the grid averages
        for (size_t i = 0, o = 0; i < b.n; ++i) {
            const int count = int((*grid)[2 * i]) * int((*grid)[2 * i + 1]);
            float sum[3] = {0, 0, 0};
            for (int j = 0; j < count; ++j, ++o) {
                float rgb[3];
                marbleColour(scale_ * sub->p.y[o] + variation_ * (*f)[o], rgb);
                for (int k = 0; k < 3; ++k) sum[k] += rgb[k];
            }
            for (int k = 0; k < 3; ++k) out.c[k][i] = sum[k] / float(count);
        }
    }

  private:
    /// Grid points along each footprint edge: the phase scale·p.y +
    /// variation·FBm changes along an edge e by about scale·(|e.y| +
    /// variation·n·|e|) (FBm's gradient: n octaves of slope about 1 each,
    /// ω·λ ≈ 1), n its octave count there; one point per kMarblePhaseStep of
    /// that, at most kMarbleMaxStrata. A NaN footprint gets one point, an
    /// infinite one the most (its points then are non-finite: noise 0).
    void strata(const TexCoord3D& tc, size_t i, float& nx, float& ny) const {
        const float sc2 = float(scale_ * scale_);
        const float ax = tc.dpdx.x[i], ay = tc.dpdx.y[i], az = tc.dpdx.z[i];
        const float bx = tc.dpdy.x[i], by = tc.dpdy.y[i], bz = tc.dpdy.z[i];
        const float la2 = ax * ax + ay * ay + az * az, lb2 = bx * bx + by * by + bz * bz;
        const float octaves = octaveCount(la2 * sc2, lb2 * sc2, s_.maxOctaves);
        const float v = float(std::abs(variation_)) * std::max(1.0f, octaves), sc = float(std::abs(scale_));
        auto points = [&](float ey, float l2) {
            const float phase = sc * (std::abs(ey) + v * std::sqrt(l2));
            const float n = std::ceil(phase / kMarblePhaseStep);
            return n >= 1 && n <= kMarbleMaxStrata ? n : n > kMarbleMaxStrata ? float(kMarbleMaxStrata) : 1.0f;
        };
        nx = points(ay, la2);
        ny = points(by, lb2);
    }
    /// Radians of phase per grid point, chosen on a marble cylinder of its
    /// own (not a bench scene): 0.1 / 0.15 / 0.2 / 0.3 gave RMSE 0.026 /
    /// 0.028 / 0.028 / 0.045 at 3.7 / 2.3 / 2.9 / 1.4× the clamp's time (the
    /// clamp: 0.050). The grid's points are unclamped point samples; clamped
    /// ones gave 0.032 at 0.2.
    static constexpr float kMarblePhaseStep = 0.15f;
    static constexpr int kMarbleMaxStrata = 4;

    double scale_, variation_;
    bool adaptive_;
};

}  // namespace

std::vector<ParamSpec> noiseParams(bool adaptive) {
    using K = ParamKind;
    std::vector<std::pair<std::string, OctaveAA>> modes = {
        {"clamp", OctaveAA::Clamp}, {"filter", OctaveAA::Filter}, {"none", OctaveAA::None}};
    std::string doc = "clamp: octaves limited by the filter width (pbrt); filter: octaves near the footprint's size "
                      "averaged over it, finer ones by their mean; none: all octaves";
    if (adaptive) {
        modes.push_back({"adaptive", OctaveAA::Adaptive});
        doc += "; adaptive: the mean of up to 4 x 4 point samples per pixel, as many as the phase's change across it needs";
    }
    return {{"mapping", K::Mapping, nullptr, "3D mapping (default: solid, identity)"},
            noiseVariantParam("perlin: Perlin's 2002 reference; pbrt: pbrt-v3/v4's gradients"),
            seedParam(),
            periodParam("lattice period per axis in cells (0: none); octaves then use lacunarity 2"),
            enumParam<OctaveAA>("aamode", "clamp", doc, modes)};
}

void registerNoiseTextures(Registry& r) {
    using K = ParamKind;
    auto with = [](std::vector<ParamSpec> extra, bool adaptive = false) {
        auto p = noiseParams(adaptive);
        p.insert(p.end(), extra.begin(), extra.end());
        return p;
    };
    ParamSpec octaves = ParamSpec{"octaves", K::Int, 8, "most octaves summed"}.within(0, 64);
    ParamSpec roughness = ParamSpec{"roughness", K::Float, 0.5, "amplitude ratio between octaves (omega)"}.within(-4, 4);
    r.add({"noise", false, "Perlin's improved noise, a float in about ±1.036; faded to its mean 0 under minification",
           "float", with({}),
           [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
               OctaveSettings s = octaveSettings(b);
               s.maxOctaves = 1;
               return std::make_unique<FBmNode>(b.mapping3D(), s);
           }});
    r.add({"fbm", false, "fractional Brownian motion: Σ ωⁱ noise(1.99ⁱ p), octaves clamped by the filter width",
           "float", with({octaves, roughness}),
           [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
               OctaveSettings s = octaveSettings(b);
               s.maxOctaves = b.integer("octaves");
               s.omega = b.floatNumber("roughness");
               return std::make_unique<FBmNode>(b.mapping3D(), s);
           }});
    r.add({"wrinkled", false, "turbulence: Σ ωⁱ |noise(1.99ⁱ p)|, clamped octaves replaced by their mean", "float",
           with({octaves, roughness}),
           [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
               OctaveSettings s = octaveSettings(b);
               s.maxOctaves = b.integer("octaves");
               s.omega = b.floatNumber("roughness");
               s.turbulence = true;
               return std::make_unique<FBmNode>(b.mapping3D(), s);
           }});
    r.add({"windy", false,
           "pbrt's windy waves: |FBm(0.1 p, 3 octaves)| · FBm(p, 6 octaves), ω = 0.5; a period must be a multiple "
           "of 10 cells (the wind's 0.1 p then repeats too)",
           "float", with({}),
           [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
               OctaveSettings s = octaveSettings(b);
               for (int64_t p : {s.period.x, s.period.y, s.period.z})
                   if (p % 10)
                       b.fail("period", "windy's wind is FBm of 0.1·p, which repeats only if each period is a multiple "
                                        "of 10 cells, got " + nlohmann::json({s.period.x, s.period.y, s.period.z}).dump());
               return std::make_unique<WindyNode>(b.mapping3D(), s);
           }});
    ParamSpec scale{"scale", K::Float, 1, "scale of the texture space"};
    ParamSpec variation{"variation", K::Float, 0.2, "amplitude of the FBm perturbation"};
    r.add({"marble", false,
           "pbrt's marble: sin(scale·p.y + variation·FBm) through pbrt's marble colour spline; with a period it "
           "tiles along x and z (its veins run across y, where a sine of p.y cannot repeat over whole cells)",
           "rgb", with({octaves, roughness, scale, variation}, true),
           [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
               OctaveSettings s = octaveSettings(b);
               s.maxOctaves = b.integer("octaves");
               s.omega = b.floatNumber("roughness");
               return std::make_unique<MarbleNode>(b.mapping3D(), s, b.number("scale"), b.number("variation"),
                                                   b.choiceAs<OctaveAA>("aamode") == OctaveAA::Adaptive &&
                                                       !b.reference());
           }});
    // A sum of |noise| with a positive ω; marble's cubic Bézier stays inside
    // its control points' hull, [0.2, 0.6], times 1.5.
    r.setRange("wrinkled", 0, HUGE_VAL);
    r.setRange("marble", 0.3, 0.9);
}

}  // namespace texbake

// The noise-driven textures: noise, fbm, wrinkled (turbulence), windy, marble.

#include <cmath>
#include <initializer_list>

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
        if (m) {
            for (const SumJob& j : jobs) octaveSumAffine(*j.s, *m, b, j.scale, j.out, w);
            return;
        }
        Pool<TexCoord3D>::Lease tc(ctx.coords3D());
        mapping_->map3D(b, *tc);
        for (const SumJob& j : jobs) octaveSum(*j.s, *tc, j.scale, j.out, b.n, w);
    }

    std::shared_ptr<const Mapping> mapping_;
    OctaveSettings s_;
};

/// noise, fbm and wrinkled: one octave sum of the mapped point.
class FBmNode final : public OctaveNode {
  public:
    using OctaveNode::OctaveNode;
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
    void eval(EvalContext& ctx, const SampleBatch& b, Channels out) const override {
        Pool<std::vector<float>>::Lease strength(ctx.floats());
        strength->resize(b.n);
        mappedOctaveSums(ctx, b, {{&wind_, 0.1, strength->data()}, {&s_, 1.0, out.c[0]}});
        for (size_t i = 0; i < b.n; ++i) out.c[0][i] *= std::abs((*strength)[i]);
    }

  private:
    OctaveSettings wind_;
};

/// pbrt's marble: the sine of p.y perturbed by FBm, through a cubic Bézier
/// over nine colours. pbrt-v3 clamps the segment index wrongly (#252) and can
/// read past the control points at t = 1; here the index is clamped to the
/// last segment.
class MarbleNode final : public OctaveNode {
  public:
    MarbleNode(std::shared_ptr<const Mapping> m, OctaveSettings s, double scale, double variation)
        : OctaveNode(std::move(m), s), scale_(scale), variation_(variation) {
        setChannels(3);
    }
    void eval(EvalContext& ctx, const SampleBatch& b, Channels out) const override {
        static const float c[9][3] = {{.58f, .58f, .6f}, {.58f, .58f, .6f}, {.58f, .58f, .6f},
                                      {.5f, .5f, .5f},   {.6f, .59f, .58f}, {.58f, .58f, .6f},
                                      {.58f, .58f, .6f}, {.2f, .2f, .33f},  {.58f, .58f, .6f}};
        const int nSeg = 9 - 3;
        Pool<TexCoord3D>::Lease tc(ctx.coords3D());
        mapping_->map3D(b, *tc);
        Pool<std::vector<float>>::Lease f(ctx.floats());
        f->resize(b.n);
        OctaveScratch& w = ctx.workspace<OctaveScratch>();
        octaveSum(s_, *tc, scale_, f->data(), b.n, w);
        for (size_t i = 0; i < b.n; ++i) {
            double m = scale_ * tc->p.y[i] + variation_ * (*f)[i];
            float t = float(0.5 + 0.5 * std::sin(m));
            if (!(t == t)) t = 0.5f;
            int first = std::clamp(int(std::floor(t * nSeg)), 0, nSeg - 1);
            float u = t * nSeg - first;
            for (int k = 0; k < 3; ++k) {
                // de Casteljau on the four control points of the segment.
                float c0 = c[first][k], c1 = c[first + 1][k], c2 = c[first + 2][k], c3 = c[first + 3][k];
                float s0 = (1 - u) * c0 + u * c1, s1 = (1 - u) * c1 + u * c2, s2 = (1 - u) * c2 + u * c3;
                s0 = (1 - u) * s0 + u * s1;
                s1 = (1 - u) * s1 + u * s2;
                out.c[k][i] = 1.5f * ((1 - u) * s0 + u * s1);
            }
        }
    }

  private:
    double scale_, variation_;
};

}  // namespace

std::vector<ParamSpec> noiseParams() {
    using K = ParamKind;
    return {{"mapping", K::Mapping, nullptr, "3D mapping (default: solid, identity)"},
            noiseVariantParam("perlin: Perlin's 2002 reference; pbrt: pbrt-v3/v4's gradients"),
            seedParam(),
            periodParam("lattice period per axis in cells (0: none); octaves then use lacunarity 2"),
            enumParam<OctaveAA>("aamode", "clamp",
                                "clamp: octaves limited by the filter width (pbrt); filter: octaves near the "
                                "footprint's size averaged over it, finer ones by their mean; none: all octaves",
                                {{"clamp", OctaveAA::Clamp}, {"filter", OctaveAA::Filter}, {"none", OctaveAA::None}})};
}

void registerNoiseTextures(Registry& r) {
    using K = ParamKind;
    auto with = [](std::vector<ParamSpec> extra) {
        auto p = noiseParams();
        p.insert(p.end(), extra.begin(), extra.end());
        return p;
    };
    ParamSpec octaves{"octaves", K::Int, 8, "most octaves summed"};
    octaves.lo = 0;
    octaves.hi = 64;
    ParamSpec roughness{"roughness", K::Float, 0.5, "amplitude ratio between octaves (omega)"};
    roughness.lo = -4;
    roughness.hi = 4;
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
               s.omega = float(b.number("roughness"));
               return std::make_unique<FBmNode>(b.mapping3D(), s);
           }});
    r.add({"wrinkled", false, "turbulence: Σ ωⁱ |noise(1.99ⁱ p)|, clamped octaves replaced by their mean", "float",
           with({octaves, roughness}),
           [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
               OctaveSettings s = octaveSettings(b);
               s.maxOctaves = b.integer("octaves");
               s.omega = float(b.number("roughness"));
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
           "rgb", with({octaves, roughness, scale, variation}),
           [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
               OctaveSettings s = octaveSettings(b);
               s.maxOctaves = b.integer("octaves");
               s.omega = float(b.number("roughness"));
               return std::make_unique<MarbleNode>(b.mapping3D(), s, b.number("scale"), b.number("variation"));
           }});
}

}  // namespace texbake

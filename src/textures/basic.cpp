// constant, scale, mix, bilerp, uv: the textures that need no antialiasing
// of their own (pbrt leaves the product and the blend to their inputs).

#include "core/finite.h"
#include "graph/builder.h"
#include "graph/compiler.h"
#include "textures/pattern.h"
#include "texbake/error.h"
#include "texbake/vecmath.h"

namespace texbake {

namespace {

int maxChannels(std::initializer_list<Input> ins) {
    int c = 1;
    for (Input i : ins) c = std::max(c, i.channels);
    return c;
}

/// v where it is finite; else exact() (the same expression in double), saturated.
template <class F>
inline float orSaturated(float v, F exact) {
    return finiteF(v) ? v : saturateToFloat(exact());
}

/// The input's channel c, broadcasting a float input.
inline const float* chan(const ConstChannels& v, int c) { return v.c[v.count == 1 ? 0 : c]; }

class ScaleNode final : public TextureNode {
  public:
    ScaleNode(Input a, Input b) : a_(a), b_(b) { setChannels(maxChannels({a, b})); }
    unsigned reads() const override { return 0; }  // its inputs only
    void eval(EvalContext& ctx, const SampleBatch& batch, Channels out) const override {
        ConstChannels a = ctx.in(a_), b = ctx.in(b_);
        for (int c = 0; c < out.count; ++c) {
            const float *pa = chan(a, c), *pb = chan(b, c);
            float* o = out.c[c];
            // A float product is exact in double, so this is the float
            // product, saturated (numerical behaviour, docs/format.md).
            for (size_t i = 0; i < batch.n; ++i) o[i] = saturateToFloat(double(pa[i]) * pb[i]);
        }
    }
    bool hasSurfaceGradient(const Program& p) const override {
        return channels() == 1 && p.nodeOf(a_).hasSurfaceGradient(p) && p.nodeOf(b_).hasSurfaceGradient(p);
    }
    void evalSurfaceGradient(EvalContext& ctx, const Program& p, const SampleBatch& batch, float* value, float* ddu,
                             float* ddv) const override {
        SurfaceGradient a(ctx, p, a_, batch), b(ctx, p, b_, batch);
        for (size_t i = 0; i < batch.n; ++i) {  // the product rule
            const float va = (*a.value)[i], vb = (*b.value)[i];
            value[i] = saturateToFloat(double(va) * vb);
            ddu[i] = orSaturated((*a.ddu)[i] * vb + va * (*b.ddu)[i], [&] { return double((*a.ddu)[i]) * vb + double(va) * (*b.ddu)[i]; });
            ddv[i] = orSaturated((*a.ddv)[i] * vb + va * (*b.ddv)[i], [&] { return double((*a.ddv)[i]) * vb + double(va) * (*b.ddv)[i]; });
        }
    }

  private:
    Input a_, b_;
};

class MixNode final : public TextureNode {
  public:
    MixNode(Input a, Input b, Input amount) : a_(a), b_(b), amount_(amount) { setChannels(maxChannels({a, b})); }
    unsigned reads() const override { return 0; }  // its inputs only
    void eval(EvalContext& ctx, const SampleBatch& batch, Channels out) const override {
        ConstChannels a = ctx.in(a_), b = ctx.in(b_);
        const float* t = ctx.scalar(amount_);
        for (int c = 0; c < out.count; ++c) {
            const float *pa = chan(a, c), *pb = chan(b, c);
            float* o = out.c[c];
            // (1 − t)·a + t·b as pbrt writes it; amounts outside [0, 1]
            // extrapolate, as there.
            for (size_t i = 0; i < batch.n; ++i)
                o[i] = orSaturated((1 - t[i]) * pa[i] + t[i] * pb[i],
                                   [&] { return (1 - double(t[i])) * pa[i] + double(t[i]) * pb[i]; });
        }
    }
    bool hasSurfaceGradient(const Program& p) const override {
        return channels() == 1 && p.nodeOf(a_).hasSurfaceGradient(p) && p.nodeOf(b_).hasSurfaceGradient(p) &&
               p.nodeOf(amount_).hasSurfaceGradient(p);
    }
    void evalSurfaceGradient(EvalContext& ctx, const Program& p, const SampleBatch& batch, float* value, float* ddu,
                             float* ddv) const override {
        SurfaceGradient a(ctx, p, a_, batch), b(ctx, p, b_, batch), t(ctx, p, amount_, batch);
        for (size_t i = 0; i < batch.n; ++i) {
            // d[(1 − t)a + t b] = (1 − t) da + t db + (b − a) dt
            const float va = (*a.value)[i], vb = (*b.value)[i], vt = (*t.value)[i];
            const double wt = vt, wa = 1 - wt, dab = double(vb) - va;
            value[i] = orSaturated((1 - vt) * va + vt * vb, [&] { return wa * va + wt * vb; });
            ddu[i] = orSaturated((1 - vt) * (*a.ddu)[i] + vt * (*b.ddu)[i] + (vb - va) * (*t.ddu)[i],
                                 [&] { return wa * (*a.ddu)[i] + wt * (*b.ddu)[i] + dab * (*t.ddu)[i]; });
            ddv[i] = orSaturated((1 - vt) * (*a.ddv)[i] + vt * (*b.ddv)[i] + (vb - va) * (*t.ddv)[i],
                                 [&] { return wa * (*a.ddv)[i] + wt * (*b.ddv)[i] + dab * (*t.ddv)[i]; });
        }
    }

  private:
    Input a_, b_, amount_;
};

/// pbrt's bilerp, v00 at (0,0), v10 at (1,0), v01 at (0,1), v11 at (1,1),
/// written as the corner, the two edge slopes and the twist, in double: the
/// same polynomial as pbrt's (1−s)(1−t)·v00 + …, but equal corners give that
/// value at any (s, t) (pbrt's form cancels huge terms: inf − inf = NaN from
/// |s| ≈ 10¹⁹ in float), and no term can overflow (floats' (s, t) and corners
/// bound every product by about 10¹¹⁶). The extrapolated value saturates at
/// ±float's largest, as an integer output saturates at its ends.
inline float bilerpValue(double s, double t, double v00, double v01, double v10, double v11) {
    return saturateToFloat(v00 + s * (v10 - v00) + t * (v01 - v00) + s * t * ((v11 - v10) - (v01 - v00)));
}

/// Its derivatives along s and t (the slopes of the same polynomial), saturated likewise.
inline void bilerpSlopes(double s, double t, double v00, double v01, double v10, double v11, double& ds,
                         double& dt) {
    const double twist = (v11 - v10) - (v01 - v00);
    ds = std::clamp((v10 - v00) + t * twist, -kFloatMax, kFloatMax);
    dt = std::clamp((v01 - v00) + s * twist, -kFloatMax, kFloatMax);
}

class BilerpNode final : public TextureNode {
  public:
    BilerpNode(std::shared_ptr<const Mapping> m, Input v00, Input v01, Input v10, Input v11)
        : mapping_(std::move(m)), v_{v00, v01, v10, v11} {
        setChannels(maxChannels({v00, v01, v10, v11}));
    }
    unsigned reads() const override { return mapping_->reads(); }
    void eval(EvalContext& ctx, const SampleBatch& batch, Channels out) const override {
        Pool<TexCoord2D>::Lease tc(ctx.coords2D());
        mapping_->map2D(batch, *tc);
        ConstChannels v[4] = {ctx.in(v_[0]), ctx.in(v_[1]), ctx.in(v_[2]), ctx.in(v_[3])};
        for (int c = 0; c < out.count; ++c) {
            const float *p00 = chan(v[0], c), *p01 = chan(v[1], c), *p10 = chan(v[2], c), *p11 = chan(v[3], c);
            float* o = out.c[c];
            for (size_t i = 0; i < batch.n; ++i) {
                o[i] = bilerpValue(tc->s[i], tc->t[i], p00[i], p01[i], p10[i], p11[i]);
            }
        }
    }
    bool hasSurfaceGradient(const Program& p) const override {
        if (channels() != 1 || !mapping_->differentialsLinear()) return false;
        for (Input v : v_)
            if (!p.nodeOf(v).hasSurfaceGradient(p)) return false;
        return true;
    }
    void evalSurfaceGradient(EvalContext& ctx, const Program& p, const SampleBatch& batch, float* value, float* ddu,
                             float* ddv) const override {
        Pool<TexCoord2D>::Lease tc(ctx.coords2D()), along(ctx.coords2D());
        mapping_->map2D(batch, *tc);
        Pool<SampleBatch>::Lease unit(ctx.batches());
        alongSurface(batch, *unit);
        mapping_->map2D(*unit, *along);  // dsdx = ∂s/∂u, dsdy = ∂s/∂v, likewise t
        SurfaceGradient c[4] = {{ctx, p, v_[0], batch}, {ctx, p, v_[1], batch}, {ctx, p, v_[2], batch},
                                {ctx, p, v_[3], batch}};
        for (size_t i = 0; i < batch.n; ++i) {
            const double s = tc->s[i], t = tc->t[i];
            const double x[4] = {(*c[0].value)[i], (*c[1].value)[i], (*c[2].value)[i], (*c[3].value)[i]};
            // The surface's slopes: the pattern's own (through the mapping's
            // ∂s/∂u, …) plus the corners' slopes, each through the bilerp.
            double gs, gt;
            bilerpSlopes(s, t, x[0], x[1], x[2], x[3], gs, gt);
            const double su = along->dsdx[i], sv = along->dsdy[i], tu = along->dtdx[i], tv = along->dtdy[i];
            const float cu = bilerpValue(s, t, (*c[0].ddu)[i], (*c[1].ddu)[i], (*c[2].ddu)[i], (*c[3].ddu)[i]);
            const float cv = bilerpValue(s, t, (*c[0].ddv)[i], (*c[1].ddv)[i], (*c[2].ddv)[i], (*c[3].ddv)[i]);
            value[i] = bilerpValue(s, t, x[0], x[1], x[2], x[3]);  // exactly as eval forms it
            ddu[i] = saturateToFloat(gs * su + gt * tu + cu);
            ddv[i] = saturateToFloat(gs * sv + gt * tv + cv);
        }
    }

  private:
    std::shared_ptr<const Mapping> mapping_;
    Input v_[4];
};

/// pbrt-v4's DirectionMixTexture: tex1 weighted by |n · dir|, tex2 by the
/// rest, with n the surface's unit normal and dir a unit world direction.
class DirectionMixNode final : public TextureNode {
  public:
    DirectionMixNode(Input a, Input b, Vec3 dir) : a_(a), b_(b), dir_(dir) { setChannels(maxChannels({a, b})); }
    void eval(EvalContext& ctx, const SampleBatch& batch, Channels out) const override {
        ConstChannels a = ctx.in(a_), b = ctx.in(b_);
        const float dx = float(dir_.x), dy = float(dir_.y), dz = float(dir_.z);
        for (int c = 0; c < out.count; ++c) {
            const float *pa = chan(a, c), *pb = chan(b, c);
            float* o = out.c[c];
            for (size_t i = 0; i < batch.n; ++i) {
                float w = std::fabs(batch.nrm.x[i] * dx + batch.nrm.y[i] * dy + batch.nrm.z[i] * dz);
                w = std::min(w, 1.0f);  // a unit normal and direction: rounding only
                o[i] = w * pa[i] + (1 - w) * pb[i];
            }
        }
    }

  private:
    Input a_, b_;
    Vec3 dir_;
};

class UVNode final : public TextureNode {
  public:
    explicit UVNode(std::shared_ptr<const Mapping> m) : mapping_(std::move(m)) { setChannels(3); }
    void eval(EvalContext& ctx, const SampleBatch& batch, Channels out) const override {
        Pool<TexCoord2D>::Lease tc(ctx.coords2D());
        mapping_->map2D(batch, *tc);
        for (size_t i = 0; i < batch.n; ++i) {
            out.c[0][i] = tc->s[i] - std::floor(tc->s[i]);
            out.c[1][i] = tc->t[i] - std::floor(tc->t[i]);
            out.c[2][i] = 0;
        }
    }

  private:
    std::shared_ptr<const Mapping> mapping_;
};

}  // namespace

namespace {

/// The pixel's share on the surface (SampleBatch::coverage).
class CoverageNode final : public TextureNode {
  public:
    CoverageNode() { setChannels(1); }
    unsigned reads() const override { return kFieldCoverage; }
    void eval(EvalContext&, const SampleBatch& b, Channels out) const override {
        std::copy_n(b.coverage.data(), b.n, out.c[0]);
    }
};

}  // namespace

void registerBasicTextures(Registry& r) {
    using K = ParamKind;
    ParamSpec mapping2D{"mapping", K::Mapping, nullptr, "2D mapping (default: uv)"};
    NodeType constant{"constant", false, "a constant value", "float or rgb (as the value)",
                      {ParamSpec{"value", K::Value, nullptr, "the value: a number or [r, g, b]"}.needed()},
                      [](NodeBuilder& b) { return makeConstantNode(b.value("value")); }};
    r.add(constant);
    r.add({"coverage", false,
           "the pixel's share on the surface: 1 wholly on it, the covered share where the outline or the horizon "
           "crosses the pixel, 0 off it; as an output's last channel, the alpha of a swatch on no background",
           "float", {}, [](NodeBuilder&) -> std::unique_ptr<TextureNode> { return std::make_unique<CoverageNode>(); }});
    r.setRange("coverage", 0, 1);
    NodeType scale{"scale", false, "tex1 · tex2, per channel", "rgb if either input is rgb, else float",
                   {{"tex1", K::Texture, 1, "first factor"}, {"tex2", K::Texture, 1, "second factor"}},
                   [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
                       Input a = b.texture("tex1"), c = b.texture("tex2");
                       return std::make_unique<ScaleNode>(a, c);
                   }};
    scale.isPure();
    r.add(scale);
    NodeType mix{"mix", false, "(1 − amount)·tex1 + amount·tex2 (amounts outside [0, 1] extrapolate)",
                 "rgb if either input is rgb, else float",
                 {{"tex1", K::Texture, 0, "value at amount 0"},
                  {"tex2", K::Texture, 1, "value at amount 1"},
                  {"amount", K::FloatTexture, 0.5, "blend weight of tex2"}},
                 [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
                     Input a = b.texture("tex1"), c = b.texture("tex2"), t = b.floatTexture("amount");
                     return std::make_unique<MixNode>(a, c, t);
                 }};
    mix.isPure();
    r.add(mix);
    r.add({"bilerp", false, "bilinear interpolation of four values over (s, t) (not wrapped, as pbrt)",
           "rgb if any corner is rgb, else float",
           {mapping2D,
            {"v00", K::Texture, 0, "value at (s, t) = (0, 0)"},
            {"v01", K::Texture, 1, "value at (0, 1)"},
            {"v10", K::Texture, 0, "value at (1, 0)"},
            {"v11", K::Texture, 1, "value at (1, 1)"}},
           [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
               auto m = b.mapping2D();
               Input a = b.texture("v00"), c = b.texture("v01"), d = b.texture("v10"), e = b.texture("v11");
               return std::make_unique<BilerpNode>(m, a, c, d, e);
           }});
    r.add({"directionmix", false,
           "pbrt-v4's direction mix: w·tex1 + (1 − w)·tex2 with w = |n · dir|, n the surface's unit normal",
           "rgb if either input is rgb, else float",
           {{"tex1", K::Texture, 0, "value where the normal is parallel to dir"},
            {"tex2", K::Texture, 1, "value where the normal is perpendicular to dir"},
            {"dir", K::Vec3, nlohmann::json::array({0, 1, 0}), "direction in world space (normalised; not zero)"}},
           [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
               Input a = b.texture("tex1"), c = b.texture("tex2");
               const Vec3 d = b.vec3("dir");
               if (!(length(d) > 0)) throw Error(b.pointer("dir"), "dir must not be the zero vector");
               return std::make_unique<DirectionMixNode>(a, c, normalize(d));
           }});
    r.add({"uv", false, "(s − ⌊s⌋, t − ⌊t⌋, 0): the texture coordinates as a colour", "rgb",
           {mapping2D},
           [](NodeBuilder& b) -> std::unique_ptr<TextureNode> { return std::make_unique<UVNode>(b.mapping2D()); }});
    r.setRange("uv", 0, 1);  // fractional parts, and 0
}

}  // namespace texbake

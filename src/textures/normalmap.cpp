// normalmap: the shading normal of pbrt's bump mapping, as a game engine or
// renderer stores it. The surface is displaced along n by strength·height;
// the displaced partials are
//   ∂p'/∂u = ∂p/∂u + ∂h/∂u·n + h·∂n/∂u   (likewise v),
// the normal is their cross product (on the side of n), expressed in the
// tangent frame (T = ∂p/∂u normalised, B = n × T, n) or in world space, and
// encoded 0.5·n + 0.5. The height's derivatives are analytic where the
// height node gives them (TextureNode::evalSurfaceGradient: constant,
// bilerp, noise, fbm and wrinkled under a mapping whose differentials are
// linear, and scale, mix and remap of those; a bilinear image lookup where
// it is magnified — minified, the image node differences its lookups over
// half the footprint as pbrt's bump mapping does, and the noise family's
// octave clamp has already removed what the footprint cannot hold, so their
// exact gradient is the filtered height's); otherwise
// central differences with pbrt's step, ½(|∂u/∂x| + |∂u/∂y|) (0.0005 where
// that is 0), which also filter over about a pixel, the height evaluated at
// the five points of every sample in one batch.

#include <algorithm>
#include <cmath>

#include "graph/builder.h"
#include "textures/pattern.h"  // copySample, evalInChunks

namespace texbake {

namespace {

enum class Convention { OpenGL, DirectX };
enum class NormalSpace { Tangent, World };
enum class Derivatives { Exact, Central };

constexpr int kPoints = 5;  ///< per sample: the point, u + δu, u − δu, v + δv, v − δv

class NormalMapNode final : public TextureNode {
  public:
    NormalMapNode(std::shared_ptr<const Program> height, float strength, Convention c, NormalSpace s, Derivatives d)
        : height_(std::move(height)), strength_(strength), convention_(c), space_(s) {
        setChannels(3);
        analytic_ = d == Derivatives::Exact && height_->nodeOf(height_->root(0)).hasSurfaceGradient(*height_);
    }

    void eval(EvalContext& ctx, const SampleBatch& batch, Channels out) const override {
        // At most ~64K height samples at once, as supersampling does.
        if (evalInChunks(ctx, batch, out, 65536 / kPoints,
                         [&](const SampleBatch& part, Channels o) { eval(ctx, part, o); }))
            return;
        const size_t n = batch.n;
        const double s = strength_;
        if (analytic_) {
            // The height's exact derivatives, at the sample itself.
            Pool<std::vector<float>>::Lease h(ctx.floats()), hu(ctx.floats()), hv(ctx.floats());
            h->resize(n);
            hu->resize(n);
            hv->resize(n);
            height_->nodeOf(height_->root(0)).evalSurfaceGradient(ctx, *height_, batch, h->data(), hu->data(),
                                                                  hv->data());
            for (size_t i = 0; i < n; ++i) store(batch, i, s * (*h)[i], s * (*hu)[i], s * (*hv)[i], out);
            return;
        }
        Pool<SampleBatch>::Lease shifted(ctx.batches());
        Pool<std::vector<float>>::Lease steps(ctx.floats());
        steps->resize(2 * n);
        shifted->resize(n * kPoints);
        for (size_t i = 0; i < n; ++i) {
            float du, dv;
            bumpSteps(batch, i, du, dv);
            (*steps)[2 * i] = du;
            (*steps)[2 * i + 1] = dv;
            const double off[kPoints][2] = {{0, 0}, {du, 0}, {-du, 0}, {0, dv}, {0, -dv}};
            for (int k = 0; k < kPoints; ++k) copyShifted(batch, i, off[k][0], off[k][1], *shifted, i * kPoints + k);
        }
        ConstChannels h = ctx.run(*height_, *shifted);
        const float* H = h.c[0];
        for (size_t i = 0; i < n; ++i) {
            const float* hp = H + i * kPoints;
            const double du = (*steps)[2 * i], dv = (*steps)[2 * i + 1];
            store(batch, i, s * hp[0], s * (double(hp[1]) - hp[2]) / (2 * du), s * (double(hp[3]) - hp[4]) / (2 * dv),
                  out);
        }
    }

  private:
    /// The encoded normal of sample i displaced by h0 (= strength·height)
    /// with derivatives hu, hv.
    void store(const SampleBatch& batch, size_t i, double h0, double hu, double hv, Channels out) const {
        const Vec3 nn{batch.nrm.x[i], batch.nrm.y[i], batch.nrm.z[i]};
        const Vec3 pu{batch.dpdu.x[i], batch.dpdu.y[i], batch.dpdu.z[i]};
        const Vec3 pv{batch.dpdv.x[i], batch.dpdv.y[i], batch.dpdv.z[i]};
        const Vec3 nu{batch.dndu.x[i], batch.dndu.y[i], batch.dndu.z[i]};
        const Vec3 nv{batch.dndv.x[i], batch.dndv.y[i], batch.dndv.z[i]};
        Vec3 ns = cross(pu + nn * hu + nu * h0, pv + nn * hv + nv * h0);
        const double len = length(ns);
        // Where the displaced partials are parallel (a pole of the
        // sphere, where ∂p/∂u = 0): the surface's own normal.
        ns = len > 1e-30 && std::isfinite(len) ? ns * (1 / len) : nn;
        if (dot(ns, nn) < 0) ns = ns * -1.0;
        Vec3 e = ns;
        if (space_ == NormalSpace::Tangent) {
            // T along ∂p/∂u; at a pole (∂p/∂u = 0), along ∂p/∂v × n, its limit.
            Vec3 t = length(pu) > 1e-30 ? pu : cross(pv, nn);
            const double tl = length(t);
            t = tl > 1e-30 ? t * (1 / tl) : Vec3{1, 0, 0};
            const Vec3 b = cross(nn, t);
            e = {dot(ns, t), dot(ns, b), dot(ns, nn)};
        }
        if (convention_ == Convention::DirectX) e.y = -e.y;
        out.c[0][i] = float(0.5 * e.x + 0.5);
        out.c[1][i] = float(0.5 * e.y + 0.5);
        out.c[2][i] = float(0.5 * e.z + 0.5);
    }

    /// Sample i of `in` moved by (du, dv) in (u, v), to first order in p (as
    /// pbrt's bump mapping moves it), into slot o of `out`.
    static void copyShifted(const SampleBatch& in, size_t i, double du, double dv, SampleBatch& out, size_t o) {
        copySample(in, i, out, o);
        out.p.x[o] = in.p.x[i] + du * in.dpdu.x[i] + dv * in.dpdv.x[i];
        out.p.y[o] = in.p.y[i] + du * in.dpdu.y[i] + dv * in.dpdv.y[i];
        out.p.z[o] = in.p.z[i] + du * in.dpdu.z[i] + dv * in.dpdv.z[i];
        out.u[o] = in.u[i] + du;
        out.v[o] = in.v[i] + dv;
    }

    std::shared_ptr<const Program> height_;
    bool analytic_ = false;  ///< the height gives exact derivatives (evalSurfaceGradient)
    float strength_;
    Convention convention_;
    NormalSpace space_;
};

}  // namespace

void registerNormalMap(Registry& r) {
    using K = ParamKind;
    NodeType t{"normalmap", false,
               "the shading normal of the surface displaced along n by strength·height (pbrt's bump mapping), "
               "encoded 0.5·n + 0.5; the height's derivatives exact for constant, bilerp, bilinear image lookups, "
               "noise, fbm, wrinkled, and scale, mix and remap of those, else central differences over about a "
               "pixel; a periodic height gives a seamless map",
               "rgb",
               {ParamSpec{"height", K::FloatTexture, nullptr, "the height (a float node)"}.needed(),
                {"strength", K::Float, 1, "the displacement per unit of height, in surface units"},
                enumParam<Convention>("convention", "opengl", "opengl: green up (+B); directx: green down",
                                      {{"opengl", Convention::OpenGL}, {"directx", Convention::DirectX}}),
                enumParam<NormalSpace>("space", "tangent",
                                       "tangent: in the frame (∂p/∂u normalised, n × it, n); world: x, y, z",
                                       {{"tangent", NormalSpace::Tangent}, {"world", NormalSpace::World}}),
                enumParam<Derivatives>("derivatives", "exact",
                                       "exact: analytic where the height gives them, else central; central: "
                                       "pbrt's central differences (filtered over about a pixel) always",
                                       {{"exact", Derivatives::Exact}, {"central", Derivatives::Central}})},
               [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
                   // Evaluated at five points per sample.
                   auto h = b.subprogram("height", kPoints);
                   if (h->rootChannels(0) != 1) b.fail("height", "the height must be a float texture, not RGB");
                   return std::make_unique<NormalMapNode>(h, b.floatNumber("strength"),
                                                          b.choiceAs<Convention>("convention"),
                                                          b.choiceAs<NormalSpace>("space"),
                                                          b.choiceAs<Derivatives>("derivatives"));
               }};
    t.yieldsData();  // vectors: stored linear, as engines read normal maps
    r.add(t);
}

}  // namespace texbake

// The seed's other procedural textures: stripes, rings, wood. Each is a
// two-tone pattern, antialiased like the checkerboard: a stripe is a 1D
// checkerboard, so its closed form is the same exact box integral.

#include <algorithm>
#include <cmath>

#include "core/spacing.h"
#include "core/trig.h"
#include "mappings/mapping.h"
#include "noise/noise.h"
#include "textures/pattern.h"

namespace texbake {


namespace {


/// tex1 where ⌊c⌋ is even, tex2 where odd, for one coordinate c: s or t of a
/// 2D mapping, or x, y or z of a solid one.
class Stripes final : public PatternNode {
  public:
    Stripes(Setup s, std::shared_ptr<const Mapping> m, int axis)
        : PatternNode(std::move(s)), mapping_(std::move(m)), axis_(axis) {}

  protected:
    void pointWeights(EvalContext& ctx, const SampleBatch& b, float* w) const override {
        Coordinate(ctx, *this, b, false, [&](size_t i, double c, double, double) { w[i] = oddAt(c); });
    }
    void filteredWeights(EvalContext& ctx, const SampleBatch& b, float* w) const override {
        // Exact over the pixel's parallelogram: the trapezoid its two
        // derivatives along the coordinate make.
        Coordinate(ctx, *this, b, true,
                   [&](size_t i, double c, double dx, double dy) { w[i] = stripeOddFraction(c, dx, dy); });
    }

  private:
    /// Calls f(i, coordinate, its change one pixel over in x, in y) for every
    /// sample; `filtered`: with footprints at least the coordinates' spacing.
    template <typename F>
    static void Coordinate(EvalContext& ctx, const Stripes& self, const SampleBatch& b, bool filtered, F f) {
        if (!self.mapping_->is3D()) {
            Pool<TexCoord2D>::Lease tc(ctx.coords2D());
            self.mapping_->map2D(b, *tc);
            if (filtered) footprintsAtLeastSpacing(*tc, b.n);
            const auto& c = self.axis_ == 0 ? tc->s : tc->t;
            const auto& dx = self.axis_ == 0 ? tc->dsdx : tc->dtdx;
            const auto& dy = self.axis_ == 0 ? tc->dsdy : tc->dtdy;
            for (size_t i = 0; i < b.n; ++i) f(i, c[i], dx[i], dy[i]);
        } else {
            Pool<TexCoord3D>::Lease tc(ctx.coords3D());
            self.mapping_->map3D(b, *tc);
            if (filtered) footprintsAtLeastSpacing(*tc, b.n);
            int a = self.axis_ - 2;
            const auto& c = a == 0 ? tc->p.x : a == 1 ? tc->p.y : tc->p.z;
            const auto& dx = a == 0 ? tc->dpdx.x : a == 1 ? tc->dpdx.y : tc->dpdx.z;
            const auto& dy = a == 0 ? tc->dpdy.x : a == 1 ? tc->dpdy.y : tc->dpdy.z;
            for (size_t i = 0; i < b.n; ++i) f(i, c[i], dx[i], dy[i]);
        }
    }
    std::shared_ptr<const Mapping> mapping_;
    int axis_;  ///< 0 s, 1 t, 2 x, 3 y, 4 z
};

/// Concentric rings around the solid mapping's z axis: tex1 where ⌊r⌋ is
/// even, tex2 where odd, r = √(x² + y²) (the seed's "rings on teapot").
/// Wood is rings whose radius wobbles with the angle and carries noise grain.
class Rings final : public PatternNode {
  public:
    struct Wood {
        double wobble = 0, waves = 0, grain = 0, grainScale = 1;
        const NoiseLattice* lattice = nullptr;
    };
    Rings(Setup s, std::shared_ptr<const Mapping> m, Wood wood)
        : PatternNode(std::move(s)), mapping_(std::move(m)), wood_(wood) {}

  protected:
    void pointWeights(EvalContext& ctx, const SampleBatch& b, float* w) const override {
        Pool<TexCoord3D>::Lease tc(ctx.coords3D());
        mapping_->map3D(b, *tc);
        for (size_t base = 0; base < b.n; base += kRun) {
            const size_t m = std::min(kRun, b.n - base);
            double c[kRun];
            ringCoordinates(tc->p.x.data() + base, tc->p.y.data() + base, tc->p.z.data() + base, m, c);
            for (size_t i = 0; i < m; ++i) w[base + i] = oddAt(c[i]);
        }
    }
    void filteredWeights(EvalContext& ctx, const SampleBatch& b, float* w) const override {
        Pool<TexCoord3D>::Lease tc(ctx.coords3D());
        mapping_->map3D(b, *tc);
        footprintsAtLeastSpacing(*tc, b.n);
        if (!wood_.lattice) {
            for (size_t i = 0; i < b.n; ++i) {
                const double x = tc->p.x[i], y = tc->p.y[i];
                // The ring coordinate's own gradient (x, y, 0)/r, analytically;
                // on the axis, the length of the step.
                const double r = std::hypot(x, y);
                auto along = [&](float dx, float dy) {
                    return r > 0 ? std::abs((x * dx + y * dy) / r) : std::hypot(dx, dy);
                };
                // The coordinate's changes one pixel over in x and in y make a
                // trapezoid over the parallelogram footprint.
                w[i] = stripeOddFraction(r, along(tc->dpdx.x[i], tc->dpdx.y[i]), along(tc->dpdy.x[i], tc->dpdy.y[i]));
            }
            return;
        }
        // Wood's coordinate has noise in it: measure its change across the
        // footprint (a width estimate, not a derivative of the mapping), at
        // the point and half a pixel step either way in x and in y: five
        // coordinates per sample, their noise by the batch kernel.
        for (size_t base = 0; base < b.n; base += kRun) {
            const size_t m = std::min(kRun, b.n - base);
            double px[kPts * kRun], py[kPts * kRun], pz[kPts * kRun], c[kPts * kRun];
            for (size_t i = 0; i < m; ++i) {
                const size_t j = base + i;
                const double x = tc->p.x[j], y = tc->p.y[j], z = tc->p.z[j];
                const float d[2][3] = {{tc->dpdx.x[j], tc->dpdx.y[j], tc->dpdx.z[j]},
                                       {tc->dpdy.x[j], tc->dpdy.y[j], tc->dpdy.z[j]}};
                px[i] = x, py[i] = y, pz[i] = z;
                for (int a = 0; a < 2; ++a)
                    for (int sgn = 0; sgn < 2; ++sgn) {
                        const size_t k = (1 + 2 * a + sgn) * m + i;
                        px[k] = sgn ? x - 0.5 * d[a][0] : x + 0.5 * d[a][0];
                        py[k] = sgn ? y - 0.5 * d[a][1] : y + 0.5 * d[a][1];
                        pz[k] = sgn ? z - 0.5 * d[a][2] : z + 0.5 * d[a][2];
                    }
            }
            ringCoordinates(px, py, pz, kPts * m, c);
            for (size_t i = 0; i < m; ++i) {
                double ddx = std::abs(c[1 * m + i] - c[2 * m + i]), ddy = std::abs(c[3 * m + i] - c[4 * m + i]);
                // Far out the differences round to 0 (a ring coordinate of
                // 4·10³⁸ is spaced 2⁷⁶ apart): where the footprint moves, they
                // are at least the coordinate's spacing (core/spacing.h).
                const size_t j = base + i;
                const bool moves = tc->dpdx.x[j] != 0 || tc->dpdx.y[j] != 0 || tc->dpdx.z[j] != 0 ||
                                   tc->dpdy.x[j] != 0 || tc->dpdy.y[j] != 0 || tc->dpdy.z[j] != 0;
                const double g = spacingOf(c[i]);
                if (moves && 0.5 * (ddx + ddy) < g) ddx = ddy = g;
                w[base + i] = stripeOddFraction(c[i], ddx, ddy);
            }
        }
    }

  private:
    static constexpr size_t kRun = 64;
    static constexpr size_t kPts = 5;  ///< coordinates per sample wood's filter needs

    /// The ring coordinate at n ≤ kPts·kRun points: r, or for wood r + wobble·
    /// sin(waves·θ + z) + grain·noise(g·x, g·y, g·z/4), the noise of all n
    /// points by one batch call (the same bits as a call per point).
    void ringCoordinates(const double* x, const double* y, const double* z, size_t n, double* out) const {
        if (!wood_.lattice) {
            for (size_t i = 0; i < n; ++i) out[i] = std::hypot(x[i], y[i]);
            return;
        }
        const double g = wood_.grainScale;
        double gx[kPts * kRun], gy[kPts * kRun], gz[kPts * kRun];
        float grain[kPts * kRun];
        for (size_t i = 0; i < n; ++i) {
            gx[i] = g * x[i];
            gy[i] = g * y[i];
            gz[i] = 0.25 * g * z[i];
        }
        // The grain is stretched along z, the direction of the tree's fibres.
        noise(*wood_.lattice, gx, gy, gz, grain, n);
        // The angle term is continuous across atan2's seam: waves is whole.
        // The wobble by core/trig.h's polynomials in loops that vectorise,
        // then libm for the arguments they leave (a point or a phase that is
        // not finite, a phase beyond 1e6): each point trig::sinD(waves·
        // trig::atan2D(y, x) + z)'s bits.
        double phase[kPts * kRun], wob[kPts * kRun];
        const double waves = wood_.waves;
        for (size_t i = 0; i < n; ++i) phase[i] = waves * trig::atan2Fast(y[i], x[i]) + z[i];
        for (size_t i = 0; i < n; ++i) wob[i] = trig::sinFast(phase[i]);
        for (size_t i = 0; i < n; ++i) {
            if (std::isfinite(x[i]) && std::isfinite(y[i]) && trig::sinCosCovers(phase[i])) continue;
            phase[i] = waves * trig::atan2D(y[i], x[i]) + z[i];
            wob[i] = trig::sinD(phase[i]);
        }
        for (size_t i = 0; i < n; ++i)
            out[i] = std::hypot(x[i], y[i]) + wood_.wobble * wob[i] + wood_.grain * grain[i];
    }
    std::shared_ptr<const Mapping> mapping_;
    Wood wood_;
};

}  // namespace

void registerStripesRingsWood(Registry& r) {
    using K = ParamKind;
    const ParamSpec strata = strataParam();
    const ParamSpec aamode = patternAAModeParam();
    r.add({"stripes", false,
           "tex1 where ⌊c⌋ is even, tex2 where odd, for c = s or t (2D mapping) or x, y or z (solid mapping)",
           "rgb if either input is rgb, else float",
           {{"mapping", K::Mapping, nullptr, "2D mapping for axis s or t (default uv); solid for x, y, z"},
            enumParam<int>("axis", "s", "the coordinate the stripes cut", {{"s", 0}, {"t", 1}, {"x", 2}, {"y", 3}, {"z", 4}}),
            {"tex1", K::Texture, 1, "even stripes"},
            {"tex2", K::Texture, 0, "odd stripes"},
            aamode,
            strata},
           [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
               const int axis = b.choiceAs<int>("axis");  // s, t of a 2D mapping; x, y, z of a solid one
               auto m = axis < 2 ? b.mapping2D() : b.mapping3D();
               return std::make_unique<Stripes>(patternSetup(b, "tex1", "tex2"), m, axis);
           }});
    // Rings and wood are centred on the z axis: no translate of the pattern
    // maps it onto itself, so neither can tile.
    const std::string centred =
        "its rings are centred on the z axis, so it cannot repeat (bake a tileable grain with fbm or wrinkled)";
    NodeType rings{"rings", false,
           "concentric rings about the solid mapping's z axis: tex1 where ⌊√(x² + y²)⌋ is even; centred, so it "
           "cannot tile (no period)",
           "rgb if either input is rgb, else float",
           {{"mapping", K::Mapping, nullptr, "3D mapping (default solid)"},
            {"tex1", K::Texture, 1, "even rings"},
            {"tex2", K::Texture, 0, "odd rings"},
            aamode,
            strata},
           [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
               auto m = b.mapping3D();
               return std::make_unique<Rings>(patternSetup(b, "tex1", "tex2"), m, Rings::Wood{});
           }};
    rings.refuses("period", centred);
    r.add(std::move(rings));
    ParamSpec waves = ParamSpec{"waves", K::Int, 6, "wobbles per turn"}.within(0, 1000);
    NodeType wood{"wood", false,
           "rings whose radius wobbles, r + wobble·sin(waves·θ + z), with noise grain: "
           "tex1 light wood, tex2 the dark rings; centred, so it cannot tile (no period)",
           "rgb if either input is rgb, else float",
           {{"mapping", K::Mapping, nullptr, "3D mapping (default solid); the tree's axis is z"},
            {"tex1", K::Texture, {0.72, 0.5, 0.27}, "early wood"},
            {"tex2", K::Texture, {0.42, 0.25, 0.1}, "late wood (the rings)"},
            {"wobble", K::Float, 0.15, "amplitude of the ring's wobble"},
            waves,
            {"grain", K::Float, 0.4, "amplitude of the noise grain"},
            {"grainscale", K::Float, 4, "frequency of the grain"},
            noiseVariantParam("noise of the grain"),
            seedParam(),
            aamode,
            strata},
           [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
               auto m = b.mapping3D();
               Rings::Wood w{b.number("wobble"), double(b.integer("waves")), b.number("grain"),
                             b.number("grainscale"), &latticeOf(b)};
               return std::make_unique<Rings>(patternSetup(b, "tex1", "tex2"), m, w);
           }};
    wood.refuses("period", centred);
    r.add(std::move(wood));
    // The blends of tex1 and tex2 stay between them: [0, 1] for the defaults,
    // wood's two colours' channels for wood.
    r.setRange("stripes", 0, 1);
    r.setRange("rings", 0, 1);
    r.setRange("wood", 0.1, 0.72);
}

}  // namespace texbake

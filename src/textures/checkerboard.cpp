// pbrt's checkerboard, 2D and 3D, and pbrt's polka dots.

#include <cmath>

#include "texbake/mapping.h"
#include "texbake/noise.h"
#include "textures/pattern.h"

namespace texbake {

namespace {

/// tex1 where ⌊s⌋ + ⌊t⌋ is even, tex2 where it is odd.
class Checkerboard2D final : public PatternNode {
  public:
    Checkerboard2D(Setup s, std::shared_ptr<const Mapping> m, NoisePeriod p)
        : PatternNode(std::move(s)), mapping_(std::move(m)), period_(p) {}

  protected:
    void pointWeights(EvalContext& ctx, const SampleBatch& b, float* w) const override {
        Pool<TexCoord2D>::Lease tc(ctx.coords2D());
        mapping_->map2D(b, *tc);
        for (size_t i = 0; i < b.n; ++i) {
            // Odd parity of the sum: exactly one of the two is odd.
            const float a = oddAt(tc->s[i], period_.x), c = oddAt(tc->t[i], period_.y);
            w[i] = a + c - 2 * a * c;
        }
    }
    void filteredWeights(EvalContext& ctx, const SampleBatch& b, float* w) const override {
        Pool<TexCoord2D>::Lease tc(ctx.coords2D());
        mapping_->map2D(b, *tc);
        for (size_t i = 0; i < b.n; ++i) {
            // The box is the bounding box of the pixel's footprint in (s, t):
            // half-widths ½(|∂s/∂x| + |∂s/∂y|). (pbrt-v3 uses max(|∂s/∂x|, |∂s/∂y|),
            // a box up to twice as wide, which over-blurs.)
            double ds = 0.5 * (std::abs(tc->dsdx[i]) + std::abs(tc->dsdy[i]));
            double dt = 0.5 * (std::abs(tc->dtdx[i]) + std::abs(tc->dtdy[i]));
            double a = filteredOddFraction(tc->s[i], ds, period_.x), c = filteredOddFraction(tc->t[i], dt, period_.y);
            // Odd parity of the sum: exactly one of the two is odd.
            w[i] = float(a + c - 2 * a * c);
        }
    }

  private:
    std::shared_ptr<const Mapping> mapping_;
    NoisePeriod period_;
};

/// tex1 where ⌊x⌋ + ⌊y⌋ + ⌊z⌋ is even, tex2 where it is odd.
class Checkerboard3D final : public PatternNode {
  public:
    Checkerboard3D(Setup s, std::shared_ptr<const Mapping> m, NoisePeriod p)
        : PatternNode(std::move(s)), mapping_(std::move(m)), period_(p) {}

  protected:
    void pointWeights(EvalContext& ctx, const SampleBatch& b, float* w) const override {
        Pool<TexCoord3D>::Lease tc(ctx.coords3D());
        mapping_->map3D(b, *tc);
        for (size_t i = 0; i < b.n; ++i) {
            const float a = oddAt(tc->p.x[i], period_.x), c = oddAt(tc->p.y[i], period_.y);
            const float d = oddAt(tc->p.z[i], period_.z), ac = a + c - 2 * a * c;
            w[i] = ac + d - 2 * ac * d;
        }
    }
    void filteredWeights(EvalContext& ctx, const SampleBatch& b, float* w) const override {
        Pool<TexCoord3D>::Lease tc(ctx.coords3D());
        mapping_->map3D(b, *tc);
        for (size_t i = 0; i < b.n; ++i) {
            auto half = [](float a, float c) { return 0.5 * (std::abs(a) + std::abs(c)); };
            double a = filteredOddFraction(tc->p.x[i], half(tc->dpdx.x[i], tc->dpdy.x[i]), period_.x);
            double c = filteredOddFraction(tc->p.y[i], half(tc->dpdx.y[i], tc->dpdy.y[i]), period_.y);
            double d = filteredOddFraction(tc->p.z[i], half(tc->dpdx.z[i], tc->dpdy.z[i]), period_.z);
            // The three axes are independent over a box: P(odd sum) = (1 − Π(1 − 2pᵢ)) / 2.
            w[i] = float(0.5 * (1 - (1 - 2 * a) * (1 - 2 * c) * (1 - 2 * d)));
        }
    }

  private:
    std::shared_ptr<const Mapping> mapping_;
    NoisePeriod period_;
};

/// pbrt's random polka dots: a dot in about 39% of the unit cells, radius .35,
/// its centre shifted by up to .15. tex1 is outside, tex2 inside — unlike
/// pbrt-v2..v4, which swap them (they pass `inside` as `outside`).
class Dots final : public PatternNode {
  public:
    Dots(Setup s, std::shared_ptr<const Mapping> m, const NoiseLattice& l, NoisePeriod period)
        : PatternNode(std::move(s)), mapping_(std::move(m)), lattice_(l), period_(period) {}

  protected:
    void pointWeights(EvalContext& ctx, const SampleBatch& b, float* w) const override {
        Pool<TexCoord2D>::Lease tc(ctx.coords2D());
        mapping_->map2D(b, *tc);
        for (size_t i = 0; i < b.n; ++i) {
            double s = tc->s[i], t = tc->t[i];
            double sc = std::floor(s + .5), tc2 = std::floor(t + .5);
            w[i] = 0;
            // Strictly positive: many cell centres give exactly 0.
            // With a period the noise lattice wraps, so cells sc and sc + P
            // (likewise t) draw the same dot: the pattern repeats.
            if (noise(lattice_, sc + .5, tc2 + .5, .5, period_) > 0) {
                const double radius = .35, maxShift = .5 - radius;
                double sCenter = sc + maxShift * noise(lattice_, sc + 1.5, tc2 + 2.8, .5, period_);
                double tCenter = tc2 + maxShift * noise(lattice_, sc + 4.5, tc2 + 9.8, .5, period_);
                double ds = s - sCenter, dt = t - tCenter;
                if (ds * ds + dt * dt < radius * radius) w[i] = 1;
            }
        }
    }

  private:
    std::shared_ptr<const Mapping> mapping_;
    const NoiseLattice& lattice_;
    NoisePeriod period_;
};

}  // namespace

void registerPatternTextures(Registry& r) {
    using K = ParamKind;
    const ParamSpec strata = strataParam();
    ParamSpec dimension{"dimension", K::Int, 2, "2: over (s, t) of a 2D mapping; 3: over a solid mapping's point"};
    dimension.lo = 2;
    dimension.hi = 3;
    r.add({"checkerboard", false,
           "tex1 where ⌊s⌋ + ⌊t⌋ (+ ⌊z⌋ in 3D) is even, tex2 where odd; closedform is the exact box "
           "integral over the footprint's bounding box",
           "rgb if either input is rgb, else float",
           {{"mapping", K::Mapping, nullptr, "2D mapping (default uv), or 3D (default solid) with dimension 3"},
            {"tex1", K::Texture, 1, "even cells"},
            {"tex2", K::Texture, 0, "odd cells"},
            dimension,
            patternAAModeParam(),
            strata,
            periodParam("cells per axis (s, t, or x, y, z in 3D) after which the cell index wraps (0: never): an "
                        "odd period tiles an odd number of cells; the board already repeats every 2 cells")},
           [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
               bool is3D = b.integer("dimension") == 3;
               auto m = is3D ? b.mapping3D() : b.mapping2D();
               auto s = patternSetup(b, "tex1", "tex2");
               if (is3D) return std::make_unique<Checkerboard3D>(std::move(s), m, periodOf(b));
               return std::make_unique<Checkerboard2D>(std::move(s), m, periodOf(b));
           }});
    r.add({"dots", false, "pbrt's random polka dots (with inside and outside the right way round)",
           "rgb if either input is rgb, else float",
           {{"mapping", K::Mapping, nullptr, "2D mapping (default uv)"},
            {"inside", K::Texture, 1, "inside the dots"},
            {"outside", K::Texture, 0, "between the dots"},
            supersampleOnlyAAModeParam("antialiasing (no closed form for dots)"),
            strata,
            noiseVariantParam("noise that places the dots"),
            seedParam(),
            periodParam("[cells along s, cells along t, 0]: the dots repeat after that many cells (0: never); "
                        "a bake spanning whole periods tiles")},
           [](NodeBuilder& b) -> std::unique_ptr<TextureNode> {
               auto m = b.mapping2D();
               auto s = patternSetup(b, "outside", "inside");
               return std::make_unique<Dots>(std::move(s), m, latticeOf(b), periodOf(b));
           }});
}

}  // namespace texbake

// pbrt's checkerboard, 2D and 3D.

#include <cmath>
#include <cstring>
#include <vector>

#include "core/coverage.h"
#include "core/spacing.h"
#include "mappings/mapping.h"
#include "noise/noise.h"
#include "textures/cell_span.h"
#include "textures/cells.h"
#include "textures/dot_share.h"
#include "textures/pattern.h"

namespace texbake {

namespace {

/// A checkerboard's closed form over n samples: `first(base, m, w, general)`
/// (the per-ISA pass of cells.h) writes the cell's parity, exact where a
/// footprint lies inside one cell, and flags the rest, which `general(i)`
/// answers; in runs of 64.
template <typename First, typename General>
void insideCellFirst(size_t n, float* w, First first, General general) {
    constexpr size_t kRun = 64;
    for (size_t base = 0; base < n; base += kRun) {
        const size_t m = std::min(kRun, n - base);
        unsigned char flagged[kRun];
        first(base, m, w + base, flagged);
        for (size_t j = 0; j < m; ++j)
            if (flagged[j]) w[base + j] = general(base + j);
    }
}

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
        footprintsAtLeastSpacing(*tc, b.n);
        const bool oddPeriod = period_.x % 2 != 0 || period_.y % 2 != 0;
        if (oddPeriod) {
            for (size_t i = 0; i < b.n; ++i) w[i] = generalWeight(*tc, i, true);
            return;
        }
        insideCellFirst(
            b.n, w,
            [&](size_t base, size_t m, float* out, unsigned char* general) {
                cellKernels().inside2D(tc->s.data() + base, tc->t.data() + base, tc->dsdx.data() + base,
                                       tc->dsdy.data() + base, tc->dtdx.data() + base, tc->dtdy.data() + base, m,
                                       out, general);
            },
            [&](size_t i) { return generalWeight(*tc, i, false); });
    }

  private:
    /// The weight where the footprint's box crosses cell edges.
    float generalWeight(const TexCoord2D& tc, size_t i, bool oddPeriod) const {
        const double s = tc.s[i], t = tc.t[i];
        const double sx = tc.dsdx[i], sy = tc.dsdy[i], tx = tc.dtdx[i], ty = tc.dtdy[i];
        // Where the footprint's box crosses cell edges of both axes, the
        // exact integral over the parallelogram (Green's theorem; NaN
        // where it does not claim exactness, e.g. a degenerate footprint).
        const double ds = 0.5 * (std::abs(sx) + std::abs(sy)), dt = 0.5 * (std::abs(tx) + std::abs(ty));
        if (!oddPeriod && fastFloor(s - ds) != fastFloor(s + ds) && fastFloor(t - dt) != fastFloor(t + dt)) {
            const double f = parallelogramCheckerFraction(s, t, sx, sy, tx, ty);
            if (f == f) return float(f);
        }
        // Otherwise each axis's exact mean over the parallelogram (the
        // trapezoid of its two derivatives), the axes taken as independent:
        // exact where the box crosses edges of one axis only (the other's
        // cell is then constant), and for an axis-aligned footprint.
        // (pbrt-v3 boxes max(|∂s/∂x|, |∂s/∂y|) each side, which over-blurs.)
        double a = footprintOddFraction(s, sx, sy, period_.x);
        double c = footprintOddFraction(t, tx, ty, period_.y);
        // Odd parity of the sum: exactly one of the two is odd.
        return float(a + c - 2 * a * c);
    }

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
        footprintsAtLeastSpacing(*tc, b.n);
        const bool oddPeriod = period_.x % 2 != 0 || period_.y % 2 != 0 || period_.z % 2 != 0;
        if (oddPeriod) {
            for (size_t i = 0; i < b.n; ++i) w[i] = generalWeight(*tc, i);
            return;
        }
        insideCellFirst(
            b.n, w,
            [&](size_t base, size_t m, float* out, unsigned char* general) {
                const double* const pos[3] = {tc->p.x.data() + base, tc->p.y.data() + base, tc->p.z.data() + base};
                const float* const dx[3] = {tc->dpdx.x.data() + base, tc->dpdx.y.data() + base,
                                            tc->dpdx.z.data() + base};
                const float* const dy[3] = {tc->dpdy.x.data() + base, tc->dpdy.y.data() + base,
                                            tc->dpdy.z.data() + base};
                cellKernels().inside3D(pos, dx, dy, m, out, general);
            },
            [&](size_t i) { return generalWeight(*tc, i); });
    }

  private:
    /// The weight where the footprint's box crosses cell faces.
    float generalWeight(const TexCoord3D& tc, size_t i) const {
        const int64_t period[3] = {period_.x, period_.y, period_.z};
        const double p[3] = {tc.p.x[i], tc.p.y[i], tc.p.z[i]};
        const double dx[3] = {tc.dpdx.x[i], tc.dpdx.y[i], tc.dpdx.z[i]};
        const double dy[3] = {tc.dpdy.x[i], tc.dpdy.y[i], tc.dpdy.z[i]};
        // Where the footprint's box crosses cell faces of two or more
        // axes, their parities are correlated along it: exact rows.
        int crossing = 0;
        for (int k = 0; k < 3; ++k) {
            const double e = 0.5 * (std::abs(dx[k]) + std::abs(dy[k]));
            crossing += fastFloor(p[k] - e) != fastFloor(p[k] + e);
        }
        if (crossing >= 2) {
            const double f = parallelogramSolidCheckerFraction(p, dx, dy, period);
            if (f == f) return float(f);
        }
        double a = footprintOddFraction(p[0], dx[0], dy[0], period_.x);
        double c = footprintOddFraction(p[1], dx[1], dy[1], period_.y);
        double d = footprintOddFraction(p[2], dx[2], dy[2], period_.z);
        // The three axes are independent over a box: P(odd sum) = (1 − Π(1 − 2pᵢ)) / 2.
        return float(0.5 * (1 - (1 - 2 * a) * (1 - 2 * c) * (1 - 2 * d)));
    }

    std::shared_ptr<const Mapping> mapping_;
    NoisePeriod period_;
};

}  // namespace

void registerCheckerboard(Registry& r) {
    using K = ParamKind;
    const ParamSpec strata = strataParam();
    ParamSpec dimension = ParamSpec{"dimension", K::Int, 2, "2: over (s, t) of a 2D mapping; 3: over a solid mapping's point"}.within(2, 3);
    r.add({"checkerboard", false,
           "tex1 where ⌊s⌋ + ⌊t⌋ (+ ⌊z⌋ in 3D) is even, tex2 where odd; closedform: 2D, the exact mean over "
           "the pixel's parallelogram footprint (up to 4 cells across); 3D, exact rows over it (up to 8 rows, "
           "1/8 cell apart) where two or more axes cross, else each axis's exact mean, combined",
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
    r.setRange("checkerboard", 0, 1);  // a blend of tex1 and tex2 with weights in [0, 1]
}

}  // namespace texbake

// pbrt's polka dots (dots), with their closed form: the share of the
// footprint the dots cover.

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

/// A cell of one lattice period and how many cells of the period have the
/// same noise at their centres.
struct CellKind {
    int64_t cell, count;
};

/// The cells of one period of p > 0 cells that the noise can tell apart at a
/// cell's centre, with how many cells each stands for. The noise sees a cell
/// c only as (c mod p) & 255 and its neighbour ((c + 1) mod p) & 255 (split,
/// noise/lattice.h), so past 256 cells a cell c < p − 1 looks like cell
/// c & 255, and only the last, p − 1 (whose neighbour wraps to 0), is a kind
/// of its own.
std::vector<CellKind> cellKinds(int64_t p) {
    std::vector<CellKind> kinds;
    if (p <= 256) {
        for (int64_t c = 0; c < p; ++c) kinds.push_back({c, 1});
        return kinds;
    }
    for (int64_t c = 0; c < 256; ++c) kinds.push_back({c, (p - 2 - c) / 256 + 1});  // c, c + 256, ... up to p − 2
    kinds.push_back({p - 1, 1});
    return kinds;
}

/// pbrt's random polka dots: a dot in about 39% of the unit cells, radius .35,
/// its centre shifted by up to .15. tex1 is outside, tex2 inside — unlike
/// pbrt-v2..v4, which swap them (they pass `inside` as `outside`).
class Dots final : public PatternNode {
  public:
    Dots(Setup s, std::shared_ptr<const Mapping> m, const NoiseLattice& l, NoisePeriod period)
        : PatternNode(std::move(s)), mapping_(std::move(m)), lattice_(l), period_(period) {
        // The pattern's mean, what a footprint over many cells sees: the
        // share of cells with a dot times the dot's area, counted over one
        // period of cells (256, or `period`) through the cells the noise
        // tells apart (cellKinds: at most 257 per axis, so a period of 10¹²
        // cells costs what 257 do). Where both periods are at most 256 the
        // same loop fills hasDot_.
        const int64_t ps = period_.x > 0 ? period_.x : 256, pt = period_.y > 0 ? period_.y : 256;
        const bool table = ps <= 256 && pt <= 256;
        if (table) {
            ps_ = ps;
            pt_ = pt;
            hasDot_.assign(size_t(ps * pt + 31) / 32, 0);
        }
        double withDot = 0;
        const std::vector<CellKind> kindsS = cellKinds(ps);
        for (const CellKind& j : cellKinds(pt))
            for (const CellKind& i : kindsS) {
                if (!(noise(lattice_, double(i.cell) + .5, double(j.cell) + .5, .5, period_) > 0)) continue;
                withDot += double(i.count) * double(j.count);
                if (table) {  // (only then is j·ps + i small)
                    const int64_t k = j.cell * ps + i.cell;  // the bit tableBit reads
                    hasDot_[size_t(k) >> 5] |= uint32_t(1) << (k & 31);
                }
            }
        mean_ = withDot / (double(ps) * double(pt)) * M_PI * kDotRadius * kDotRadius;
    }

  protected:
    static constexpr double kMaxShift = .5 - kDotRadius;


    /// The dot of cell (sc, tc) (its centre), if the cell has one.
    bool dotOf(double sc, double tc, double& cs, double& ct) const {
        // Strictly positive: many cell centres give exactly 0.
        if (!(noise(lattice_, sc + .5, tc + .5, .5, period_) > 0)) return false;
        cs = sc + kMaxShift * noise(lattice_, sc + 1.5, tc + 2.8, .5, period_);
        ct = tc + kMaxShift * noise(lattice_, sc + 4.5, tc + 9.8, .5, period_);
        return true;
    }

    /// dotOf's answers for the cells a batch's footprints touched last: the
    /// pieces of one footprint and neighbouring pixels share most cells, and
    /// dotOf is three noise lookups. Direct-mapped by the cell's coordinates;
    /// the answers are dotOf's own, so the bits do not change.
    struct DotCache {
        static constexpr int kSize = 64;
        double r[kSize], c[kSize], cs[kSize], ct[kSize];
        bool has[kSize];
        DotCache() { std::fill(r, r + kSize, NAN); }  // NaN matches no cell
    };
    bool dotOf(double sc, double tc, double& cs, double& ct, DotCache& cache) const {
        uint64_t a, b;
        std::memcpy(&a, &sc, 8);
        std::memcpy(&b, &tc, 8);
        const int k = int(((a * 0x9E3779B97F4A7C15ULL) ^ (b * 0xC2B2AE3D27D4EB4FULL)) >> 58);
        if (!(cache.r[k] == sc && cache.c[k] == tc)) {
            cache.r[k] = sc;
            cache.c[k] = tc;
            cache.has[k] = dotOf(sc, tc, cache.cs[k], cache.ct[k]);
        }
        cs = cache.cs[k];
        ct = cache.ct[k];
        return cache.has[k];
    }

    /// The share of the parallelogram centred at (s, t) and spanned by
    /// (sx, tx), (sy, ty) that the dots cover: the sum of each near dot's
    /// dotShare (textures/dot_share.h).
    double coverage(double s, double t, double sx, double sy, double tx, double ty, DotCache& cache) const {
        const double ds = 0.5 * (std::abs(sx) + std::abs(sy)), dt = 0.5 * (std::abs(tx) + std::abs(ty));
        // Dots stay inside their cells (radius + shift = ½): the cells the
        // footprint's box touches are all that can reach it.
        const double r0 = std::floor(s - ds + .5), r1 = std::floor(s + ds + .5);
        const double c0 = std::floor(t - dt + .5), c1 = std::floor(t + dt + .5);
        // Counted loops: a cell index steps by 1 only where doubles resolve
        // it (the caller sees to that), and a count cannot fail to end.
        const int nr = int(r1 - r0), nc = int(c1 - c0);
        double covered = 0;
        for (int j = 0; j <= nc; ++j)
            for (int q = 0; q <= nr; ++q) {
                const double r = r0 + q, c = c0 + j;
                double cs, ct;
                if (!dotOf(r, c, cs, ct, cache)) continue;
                covered += dotShare(s, t, sx, sy, tx, ty, cs, ct);
            }
        return std::min(covered, 1.0);
    }

    /// The share of the footprint the dots cover. A footprint wider than
    /// kPiece cells is cut into n × n equal parallelograms (the mean over it
    /// is exactly the mean of theirs, and coverage's straight edges fit the
    /// small pieces), n ≤ kMaxPieces; from kSplitMax cells on it blends into
    /// the pattern's mean, reached at twice that.
    ///
    /// coverage() for a whole batch, in stages over arrays so that the
    /// per-cell and per-dot decisions (which cells hold a dot, which dots
    /// reach the piece) are not branches, which mispredicted about as often
    /// as not: the pieces first, then the dotted cells each piece's box
    /// touches (from hasDot_, kept where a cell qualifies), then each such
    /// dot's share in one loop (its side, outside, inside or on the edge,
    /// and the edge's share, selected). Each piece's shares are summed in
    /// coverage()'s order, so the weights are coverage()'s to the bit; a
    /// piece whose cells hasDot_ cannot answer (a period over 256, a box
    /// reaching ±2³⁰ or over more than three cells) goes to coverage() itself.
    void filteredWeights(EvalContext& ctx, const SampleBatch& b, float* w) const override {
        Pool<TexCoord2D>::Lease tc(ctx.coords2D());
        mapping_->map2D(b, *tc);
        // Footprints at least the coordinates' spacing (core/spacing.h): from
        // |s| or |t| = 2²⁴ on that is 2 cells, where the blend below reaches
        // the pattern's mean. (The cell loops of coverage() ran forever from
        // 2⁵³ on, where a double cell index + 1 rounds back to itself.)
        footprintsAtLeastSpacing(*tc, b.n);
        DotCache cache;
        DotsWork& k = ctx.workspace<DotsWork>();
        k.reserve(b.n);
        // The pieces, kMaxPieces² of them or one per sample that needs them.
        size_t np = 0;
        for (size_t i = 0; i < b.n; ++i) {
            k.first[i] = uint32_t(np);
            const double s = tc->s[i], t = tc->t[i];
            const double sx = tc->dsdx[i], sy = tc->dsdy[i], tx = tc->dtdx[i], ty = tc->dtdy[i];
            const double ds = 0.5 * (std::abs(sx) + std::abs(sy)), dt = 0.5 * (std::abs(tx) + std::abs(ty));
            const double extent = std::max(ds, dt);  // half the bounding box's larger side
            k.extent[i] = extent;
            if (!std::isfinite(s) || !std::isfinite(t) || !(extent < 2 * kSplitMax)) {
                w[i] = float(std::isfinite(s) && std::isfinite(t) ? mean_ : 0);
                continue;
            }
            // Pieces up to a quarter cell while kMaxPieces² of them do, then up
            // to half a cell (coverage's straight edges are rougher there).
            const double piece = extent <= kPiece * kMaxPieces ? kPiece : 2 * kPiece;
            // (piece is a power of 2, so extent ≤ piece is extent / piece ≤ 1)
            const int n = extent <= piece ? 1 : std::min(int(std::ceil(extent / piece)), kMaxPieces);
            k.pieces[i] = uint8_t(n);
            if (n == 1) {
                k.piece(np++, s, t, sx, sy, tx, ty);
                continue;
            }
            const double inv = 1.0 / n;
            for (int j = 0; j < n; ++j)
                for (int q = 0; q < n; ++q) {
                    const double fx = (q + 0.5) * inv - 0.5, fy = (j + 0.5) * inv - 0.5;
                    k.piece(np++, s + fx * sx + fy * sy, t + fx * tx + fy * ty, sx * inv, sy * inv, tx * inv, ty * inv);
                }
        }
        k.first[b.n] = uint32_t(np);
        // The dotted cells each piece's box touches (dotCells, cells.h).
        size_t nc = 0;
        if (hasDot_.empty()) {
            std::fill(k.whole.begin(), k.whole.begin() + ptrdiff_t(np), uint8_t(1));  // coverage() answers
        } else {
            cellKernels().dotCells(k.s.data(), k.t.data(), k.sx.data(), k.sy.data(), k.tx.data(), k.ty.data(), np,
                                   hasDot_.data(), int32_t(ps_), int32_t(pt_), k.r0.data(), k.c0.data(),
                                   k.keep.data(), k.whole.data());
            // The dotted cells listed in coverage()'s order (rows of t, then
            // s): each of a piece's four is written, and kept (the count
            // advanced) if keep says so; a box over three cells (whole 2,
            // a few in a hundred) looks its nine up here.
            size_t threes = 0;
            for (size_t p = 0; p < np; ++p) threes += k.whole[p] == 2;
            k.reserveCells(4 * np + 5 * threes);
            const int32_t ps = int32_t(ps_), pt = int32_t(pt_);
            for (size_t p = 0; p < np; ++p) {
                const int m = k.keep[p];
                const double r = k.r0[p], c = k.c0[p];
                if (k.whole[p] == 0) {
                    for (int q = 0; q < 4; ++q) {
                        k.cellPiece[nc] = uint32_t(p);
                        k.cellR[nc] = r + (q & 1);
                        k.cellC[nc] = c + (q >> 1);
                        nc += size_t((m >> q) & 1);
                    }
                } else if (k.whole[p] == 2) {
                    const int sr = m & 3, sc = m >> 2;
                    for (int dc = 0; dc <= sc; ++dc)
                        for (int dr = 0; dr <= sr; ++dr) {
                            const int32_t i = periodPlace(k.r0[p] + dr, ps), j = periodPlace(k.c0[p] + dc, pt);
                            k.cellPiece[nc] = uint32_t(p);
                            k.cellR[nc] = r + dr;
                            k.cellC[nc] = c + dc;
                            nc += size_t(tableBit(hasDot_.data(), j * ps + i));
                        }
                }
            }
        }
        // The dots' centres (dotOf, through the batch's cache), then their
        // shares (dotShares, cells.h).
        for (size_t c = 0; c < nc; ++c) {
            double cs = 0, ct = 0;
            dotOf(k.cellR[c], k.cellC[c], cs, ct, cache);  // a dot: hasDot_ said so
            k.dotS[c] = cs;
            k.dotT[c] = ct;
        }
        cellKernels().dotShares(k.s.data(), k.t.data(), k.sx.data(), k.sy.data(), k.tx.data(), k.ty.data(),
                                k.cellPiece.data(), k.dotS.data(), k.dotT.data(), nc, k.share.data());
        std::fill(k.covered.begin(), k.covered.begin() + ptrdiff_t(np), 0.0);
        for (size_t c = 0; c < nc; ++c) k.covered[k.cellPiece[c]] += k.share[c];
        for (size_t p = 0; p < np; ++p)
            k.covered[p] = k.whole[p] == 1 ? coverage(k.s[p], k.t[p], k.sx[p], k.sy[p], k.tx[p], k.ty[p], cache)
                                      : std::min(k.covered[p], 1.0);
        // The samples: their pieces' mean, blended into the pattern's mean.
        for (size_t i = 0; i < b.n; ++i) {
            const uint32_t p0 = k.first[i], p1 = k.first[i + 1];
            if (p0 == p1) continue;  // answered above
            double covered = 0;
            if (p1 - p0 == 1) {
                covered = k.covered[p0];
            } else {
                for (uint32_t p = p0; p < p1; ++p) covered += k.covered[p];
                const double inv = 1.0 / k.pieces[i];
                covered *= inv * inv;
            }
            const double extent = k.extent[i];
            const double a = std::clamp((extent - kSplitMax) / kSplitMax, 0.0, 1.0), blend = a * a * (3 - 2 * a);
            w[i] = float((1 - blend) * covered + blend * mean_);
        }
    }
    /// filteredWeights' arrays, per thread: per sample, per piece (the
    /// parallelograms coverage() is asked about) and per dotted cell a piece
    /// touches. reserve() sizes them for a batch, reserveCells() the cells
    /// for its pieces; they only grow.
    struct DotsWork {
        std::vector<uint32_t> first;  ///< per sample: its first piece; first[n] = the pieces' count
        std::vector<double> extent;   ///< per sample: half its box's larger side
        std::vector<uint8_t> pieces;  ///< per sample: n, where it is cut into n × n pieces
        std::vector<double> s, t, sx, sy, tx, ty, covered;  ///< per piece
        std::vector<uint8_t> whole, keep;                   ///< per piece: dotCells' answers (cells.h)
        std::vector<int32_t> r0, c0;                        ///< per piece: the lowest cell its box touches
        std::vector<uint32_t> cellPiece;                    ///< per dotted cell: its piece
        std::vector<double> cellR, cellC, dotS, dotT, share;  ///< per dotted cell: cell, dot centre, share
        void reserve(size_t n) {
            if (first.size() > n) return;
            const size_t most = n * kMaxPieces * kMaxPieces;
            first.resize(n + 1);
            extent.resize(n);
            pieces.resize(n);
            for (auto* v : {&s, &t, &sx, &sy, &tx, &ty, &covered}) v->resize(most);
            for (auto* v : {&whole, &keep}) v->resize(most);
            for (auto* v : {&r0, &c0}) v->resize(most);
        }
        void reserveCells(size_t cells) {
            if (cellPiece.size() >= cells) return;
            cellPiece.resize(cells);
            for (auto* v : {&cellR, &cellC, &dotS, &dotT, &share}) v->resize(cells);
        }
        void piece(size_t p, double ps, double pt, double psx, double psy, double ptx, double pty) {
            s[p] = ps;
            t[p] = pt;
            sx[p] = psx;
            sy[p] = psy;
            tx[p] = ptx;
            ty[p] = pty;
        }
    };
    static constexpr double kPiece = 0.25;  ///< largest half-extent coverage is given whole
    static constexpr int kMaxPieces = 2;
    static constexpr double kSplitMax = 2 * kPiece * kMaxPieces;  ///< the largest pieces: half a cell

    void pointWeights(EvalContext& ctx, const SampleBatch& b, float* w) const override {
        Pool<TexCoord2D>::Lease tc(ctx.coords2D());
        mapping_->map2D(b, *tc);
        DotCache cache;
        for (size_t i = 0; i < b.n; ++i) {
            double s = tc->s[i], t = tc->t[i];
            // With a period the noise lattice wraps, so cells sc and sc + P
            // (likewise t) draw the same dot: the pattern repeats.
            double cs, ct;
            w[i] = 0;
            if (dotOf(std::floor(s + .5), std::floor(t + .5), cs, ct, cache)) {
                const double ds = s - cs, dt = t - ct;
                if (ds * ds + dt * dt < kDotRadius * kDotRadius) w[i] = 1;
            }
        }
    }

  private:
    std::shared_ptr<const Mapping> mapping_;
    const NoiseLattice& lattice_;
    NoisePeriod period_;
    double mean_ = 0;  ///< the pattern's mean weight of tex2 (inside)
    std::vector<uint32_t> hasDot_;  ///< bit j·ps_ + i: cell (i, j) of the period holds a dot (empty: not kept)
    int64_t ps_ = 1, pt_ = 1;       ///< the periods hasDot_ covers
};

}  // namespace

void registerDots(Registry& r) {
    using K = ParamKind;
    const ParamSpec strata = strataParam();
    ParamSpec dotsAAMode = patternAAModeParam();  // closedform by default: the footprint's coverage
    r.add({"dots", false,
           "pbrt's random polka dots (with inside and outside the right way round); closedform: the share of the "
           "footprint the dots cover (each edge as a ramp over the footprint's width along the radius; footprints "
           "over a quarter cell cut into 2 × 2 pieces; blending into the pattern's mean from 1 to 2 cells)",
           "rgb if either input is rgb, else float",
           {{"mapping", K::Mapping, nullptr, "2D mapping (default uv)"},
            {"inside", K::Texture, 1, "inside the dots"},
            {"outside", K::Texture, 0, "between the dots"},
            dotsAAMode,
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
    r.setRange("dots", 0, 1);  // a blend of outside and inside with weights in [0, 1]
}

}  // namespace texbake

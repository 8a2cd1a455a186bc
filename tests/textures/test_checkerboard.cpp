// The checkerboard's antialiasing modes against independent ground truths.

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include <limits>
#include <random>
#include <vector>

#include "helpers.h"
#include "noise/noise.h"
#include "texbake/probe.h"
#include "textures/pattern.h"
#include "textures/pattern_eval.h"

using namespace texbake;
using testing::evalCheckerboard;

namespace {

/// The brute-force grids' jitter in [0, 1): a 64-bit LCG (Knuth's MMIX
/// constants), a tenth of the cost of mt19937 with uniform_real_distribution.
struct Jitter {
    uint64_t state;
    double operator()() {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        return double(state >> 11) * 0x1.0p-53;
    }
};

/// The exact area fraction of odd cells ((⌊s⌋ + ⌊t⌋) odd) inside the box
/// [s0, s1] × [t0, t1], summed cell by cell — independent of bumpInt.
double oddAreaFraction(double s0, double s1, double t0, double t1) {
    double area = 0;
    for (double i = std::floor(s0); i <= std::floor(s1); ++i)
        for (double j = std::floor(t0); j <= std::floor(t1); ++j) {
            double ws = std::min(s1, i + 1) - std::max(s0, i), wt = std::min(t1, j + 1) - std::max(t0, j);
            if (ws > 0 && wt > 0 && std::fmod(std::abs(i + j), 2.0) == 1) area += ws * wt;
        }
    return area / ((s1 - s0) * (t1 - t0));
}

}  // namespace

TEST_CASE("closedform checkerboard: exact over axis-aligned footprints, nearer the parallelogram mean than its bounding box") {
    // The closed form integrates the parallelogram exactly where it crosses
    // cell edges of both axes (parallelogramCheckerFraction), else takes
    // each axis's exact mean over the footprint (the trapezoid of its two
    // derivatives) and combines the axes as independent, P(odd sum) = a + c −
    // 2ac, which is exact there. Where the footprint is an axis-aligned
    // rectangle (∂s/∂y = ∂t/∂x = 0, or the axes swapped) it must equal the
    // exact area fraction of the odd cells in that rectangle, summed cell by
    // cell (oddAreaFraction).
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> pos(-20, 20), width(-3, 3);
    std::vector<std::array<double, 6>> aligned, general;
    for (int i = 0; i < 2000; ++i) {
        double w = std::pow(10.0, width(rng));  // widths from 1e-3 to 1e3
        std::uniform_real_distribution<double> d(-w, w);
        const double s = pos(rng), t = pos(rng), a = d(rng), b = d(rng);
        aligned.push_back(i % 2 ? std::array<double, 6>{s, t, a, 0, 0, b} : std::array<double, 6>{s, t, 0, a, b, 0});
        if (w < 3) general.push_back({s, t, a, d(rng), d(rng), b});
    }
    // The hard case of pbrt-v3 (0/0): one width zero, the other crossing an edge.
    aligned.push_back({0.3, 1.0, 0.0, 0.0, 0.2, 0.0});
    aligned.push_back({2.0, 0.5, 0.5, 0.0, 0.0, 0.0});
    aligned.push_back({2.0, 3.0, 0.0, 0.0, 0.0, 0.0});
    // Beyond ±2³⁰, where the inside-one-cell test leaves the sample to the
    // general code, and just inside it.
    aligned.push_back({3.0e9 + 768, -5.0e9, 300.0, 0.0, 0.0, 0.5});
    aligned.push_back({-1073741696.0, 1073741696.0, 0.25, 0.0, 0.0, 0.25});
    std::vector<float> got = evalCheckerboard("closedform", aligned);
    for (size_t i = 0; i < aligned.size(); ++i) {
        auto& s = aligned[i];
        double ds = 0.5 * (std::abs(float(s[2])) + std::abs(float(s[3])));  // one of the two is 0
        double dt = 0.5 * (std::abs(float(s[4])) + std::abs(float(s[5])));
        double su = float(s[0]), tv = float(s[1]);
        double expected;
        if (ds == 0 || dt == 0) {
            // A degenerate box: the 1D integral along the other axis (or the point).
            double a = ds == 0 ? std::fmod(std::abs(std::floor(su)), 2.0) : oddAreaFraction(su - ds, su + ds, 0, 1);
            double c = dt == 0 ? std::fmod(std::abs(std::floor(tv)), 2.0) : oddAreaFraction(tv - dt, tv + dt, 0, 1);
            expected = a + c - 2 * a * c;
        } else {
            expected = oddAreaFraction(su - ds, su + ds, tv - dt, tv + dt);
        }
        INFO("sample " << i << ": s=" << su << " t=" << tv << " ds=" << ds << " dt=" << dt);
        CHECK(std::isfinite(got[i]));
        CHECK(got[i] == doctest::Approx(expected).epsilon(1e-5).scale(1));
    }
    // General parallelograms: against the brute-force mean over the
    // parallelogram (a 300 × 300 midpoint grid), the closed form is finite,
    // in [0, 1], on average nearer than the exact integral over the
    // footprint's bounding box (the first closed form), and (the grid's own
    // error being ~1e-4 on average here) within 2e-4 of it on average.
    got = evalCheckerboard("closedform", general);
    double errNew = 0, errBox = 0;
    const int n = 300;
    for (size_t i = 0; i < general.size(); ++i) {
        auto& s = general[i];
        const double su = float(s[0]), tv = float(s[1]);
        const double a = float(s[2]), b = float(s[3]), c = float(s[4]), d = float(s[5]);
        double sum = 0;
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
                const double x = (k + 0.5) / n - 0.5, y = (j + 0.5) / n - 0.5;
                sum += std::fmod(std::abs(std::floor(su + a * x + b * y) + std::floor(tv + c * x + d * y)), 2.0);
            }
        const double brute = sum / (n * n);
        const double ds = 0.5 * (std::abs(a) + std::abs(b)), dt = 0.5 * (std::abs(c) + std::abs(d));
        double box;
        if (ds == 0 || dt == 0) {
            double p = ds == 0 ? std::fmod(std::abs(std::floor(su)), 2.0) : oddAreaFraction(su - ds, su + ds, 0, 1);
            double q = dt == 0 ? std::fmod(std::abs(std::floor(tv)), 2.0) : oddAreaFraction(tv - dt, tv + dt, 0, 1);
            box = p + q - 2 * p * q;
        } else {
            box = oddAreaFraction(su - ds, su + ds, tv - dt, tv + dt);
        }
        CHECK(std::isfinite(got[i]));
        CHECK(got[i] >= 0);
        CHECK(got[i] <= 1);
        errNew += std::abs(got[i] - brute);
        errBox += std::abs(box - brute);
    }
    errNew /= double(general.size());
    errBox /= double(general.size());
    MESSAGE("mean |error| over " << general.size() << " parallelograms: closed form " << errNew << ", bounding box "
                                 << errBox);
    CHECK(errNew < 0.75 * errBox);
    CHECK(errNew < 2e-4);
}

// Expected values, from three independent computations: the brute-force mean
// of the odd-parity indicator over a jittered 1500 × 1500 grid of the
// parallelogram (2.25·10⁶ points, one per stratum: its error is random, ~2e-5
// for ~20 cell edges across, so within 3e-4; a regular grid's rows can line
// up with the cells' edges, ~1/3000 each, all of one sign); the mean over 4000 rows of
// the exact share of each row (a segment walked crossing by crossing), whose
// only error is the midpoint rule's across rows (within 1e-6); and for
// axis-aligned footprints the product form of two exact 1D means.
TEST_CASE("parallelogramCheckerFraction: the exact parallelogram integral of the checkerboard, against brute force") {
    std::mt19937 rng(29);
    std::uniform_real_distribution<double> pos(-1e4, 1e4), unit(-1, 1), ang(0, 2 * M_PI);
    struct F {
        double s, t, sx, sy, tx, ty;
    };
    std::vector<F> cases;
    for (int i = 0; i < 24; ++i) {
        const double scale = std::pow(10.0, 1.5 * unit(rng) - 0.5);  // 0.01 to 10 cells
        cases.push_back({pos(rng), pos(rng), scale * unit(rng), scale * unit(rng), scale * unit(rng),
                         scale * unit(rng)});
    }
    for (int i = 0; i < 12; ++i) {  // long and thin, along an axis or at an angle: the horizon's footprints
        const double a = i % 2 ? ang(rng) : 0.2 * unit(rng) + M_PI / 2 * (i % 4 == 0);
        const double len = 2 + 20 * std::abs(unit(rng)), wid = 0.02 + 0.3 * std::abs(unit(rng));
        cases.push_back({unit(rng) * 50, unit(rng) * 50, wid * std::cos(a + M_PI / 2), len * std::cos(a),
                         wid * std::sin(a + M_PI / 2), len * std::sin(a)});
    }
    cases.push_back({0.5, 0.5, 0.3, 0.3, -0.3, 0.3});        // a diamond on a cell's centre
    cases.push_back({1.0, 1.0, 0.2, 0.0, 0.0, 0.2});         // centred on a corner: ½
    cases.push_back({0.25, 0.0, 0.01, 10.0, 0.0, 10.0});     // a thin diagonal: S(s)S(t) = ±1 along it
    cases.push_back({3.0, -2.0, 1e-3, 1.0, 1e-6, 1.0});      // nearly parallel edges, area 1e-3 of extent²
    cases.push_back({0.4, 0.7, 1e-5, 0.0, 0.0, 2e-5});       // tiny, inside one cell
    cases.push_back({1.0 - 1e-6, 2.0, 1e-5, 0, 0, 1e-5});    // tiny, across an edge
    const int n = 1500;
    int exact = 0, declined = 0;
    double worstGrid = 0;
    for (const F& c : cases) {
        const double got = parallelogramCheckerFraction(c.s, c.t, c.sx, c.sy, c.tx, c.ty);
        INFO("(" << c.s << ", " << c.t << ") + (" << c.sx << ", " << c.tx << ")ξ + (" << c.sy << ", " << c.ty
                 << ")η: " << got);
        // It claims exactness up to kParallelogramMaxCrossings / 2 cells along
        // the narrower axis (these footprints are not degenerate): NaN beyond.
        const double narrow = std::min(std::abs(c.sx) + std::abs(c.sy), std::abs(c.tx) + std::abs(c.ty));
        if (narrow > kParallelogramMaxCrossings / 2) {
            CHECK(std::isnan(got));
            ++declined;
            continue;
        }
        REQUIRE(std::isfinite(got));
        // The jitter from a 64-bit LCG and the parity from the cells' integer
        // indices (|s|, |t| < 10⁵ here): the same estimator as with mt19937 and fmod, at a
        // tenth of the time.
        double sum = 0;
        Jitter jitter{0x2545f4914f6cdd1dULL + uint64_t(&c - cases.data())};
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
                const double x = (k + jitter()) / n - 0.5, y = (j + jitter()) / n - 0.5;
                const int64_t cell = int64_t(std::floor(c.s + c.sx * x + c.sy * y)) +
                                     int64_t(std::floor(c.t + c.tx * x + c.ty * y));
                sum += double(cell & 1);
            }
        worstGrid = std::max(worstGrid, std::abs(got - sum / (double(n) * n)));
        CHECK(std::abs(got - sum / (double(n) * n)) <= 3e-4);
        // Row by row: rows along the footprint's longer axis (so each row's
        // share changes slowly across rows), each row's segment cut at every
        // integer crossing of s and of t, the parity at each piece's middle.
        const bool alongFirst = std::hypot(c.sx, c.tx) >= std::hypot(c.sy, c.ty);
        const double ls = alongFirst ? c.sx : c.sy, lt = alongFirst ? c.tx : c.ty;  // along a row
        const double as = alongFirst ? c.sy : c.sx, at = alongFirst ? c.ty : c.tx;  // across rows
        const int rows = 4000;
        double rowSum = 0;
        for (int j = 0; j < rows; ++j) {
            const double y = (j + 0.5) / rows - 0.5;
            const double s0 = c.s - 0.5 * ls + as * y, t0 = c.t - 0.5 * lt + at * y;
            std::vector<double> cuts = {0.0, 1.0};
            for (auto [x0, d] : {std::pair{s0, ls}, std::pair{t0, lt}}) {
                if (d == 0) continue;
                const double lo = std::min(x0, x0 + d), hi = std::max(x0, x0 + d);
                for (double k = std::ceil(lo); k <= hi; ++k) cuts.push_back((k - x0) / d);
            }
            std::sort(cuts.begin(), cuts.end());
            double odd = 0;
            for (size_t q = 0; q + 1 < cuts.size(); ++q) {
                const double a = std::clamp(cuts[q], 0.0, 1.0), b = std::clamp(cuts[q + 1], 0.0, 1.0);
                const double m = 0.5 * (a + b);
                odd += (b - a) * std::fmod(std::abs(std::floor(s0 + ls * m) + std::floor(t0 + lt * m)), 2.0);
            }
            rowSum += odd;
        }
        CHECK(std::abs(got - rowSum / rows) <= 1e-6);
        ++exact;
    }
    CHECK(exact + declined == int(cases.size()));
    CHECK(exact >= 30);
    MESSAGE(exact << " footprints integrated, " << declined << " declined; largest difference from the jittered grid "
                  << worstGrid);
    // Axis-aligned: the axes are independent, a + c − 2ac of the exact 1D means.
    for (int i = 0; i < 200; ++i) {
        const double s = pos(rng), t = pos(rng), a = 3 * unit(rng), b = 3 * unit(rng);
        const double p = trapezoidOddFraction(s, a, 0), q = trapezoidOddFraction(t, b, 0);
        CHECK(parallelogramCheckerFraction(s, t, a, 0, 0, b) == doctest::Approx(p + q - 2 * p * q).epsilon(1e-9));
        CHECK(parallelogramCheckerFraction(s, t, 0, a, b, 0) == doctest::Approx(p + q - 2 * p * q).epsilon(1e-9));
    }
    // Where it does not claim exactness it says so (NaN) instead of a wrong number.
    const double inf = std::numeric_limits<double>::infinity();
    CHECK(std::isnan(parallelogramCheckerFraction(0.5, 0.5, 0.1, 0, 0, 0)));        // one axis 0
    CHECK(std::isnan(parallelogramCheckerFraction(0.5, 0.5, 0.1, 0.2, 0.1, 0.2)));  // parallel axes
    CHECK(std::isnan(parallelogramCheckerFraction(0.5, 0.5, 100, 0, 0, 100)));      // 100 cells both ways
    CHECK(std::isnan(parallelogramCheckerFraction(0.5, 0.5, 1e9, 0, 0, 1)));        // 10⁹ cells one way
    CHECK(std::isnan(parallelogramCheckerFraction(inf, 0.5, 0.1, 0, 0, 0.1)));
    CHECK(std::isnan(parallelogramCheckerFraction(0.5, 0.5, std::nan(""), 0, 0, 0.1)));
    CHECK(std::isnan(parallelogramCheckerFraction(0.5, 0.5, 0, 0, 0, 0)));  // a point
}

TEST_CASE("parallelogramSolidCheckerFraction: exact rows of the solid checkerboard, against brute force") {
    // Independent reference: the parity of ⌊x⌋ + ⌊y⌋ + ⌊z⌋ (each index
    // modulo its period) averaged over a jittered 1024 × 1024 grid of the
    // parallelogram p + a·ξ + b·η (1.05·10⁶ points), written out here. A
    // segment footprint (b = 0) is one exact row: to 1e-4 (the brute force's
    // own error there is ~1e-6). Any other is exact only where no two axes'
    // faces cross one piece of a row's strip (rows at most 1/8 cell apart):
    // no per-footprint bound, but its mean error must be under a tenth of
    // that of the three axes' independent means (the closed form it replaces
    // where two or more axes cross).
    std::mt19937 rng(3141);
    std::uniform_real_distribution<double> uni(0, 1);
    Jitter jitter{0x9e3779b97f4a7c15ULL};
    auto parity = [](const double q[3], const int64_t per[3]) {
        float o = 0;
        for (int k = 0; k < 3; ++k) {
            const float v = oddAt(q[k], per[k]);
            o = o + v - 2 * o * v;
        }
        return double(o);
    };
    auto brute = [&](const double p[3], const double a[3], const double b[3], const int64_t per[3]) {
        const int n = 1024;
        double sum = 0;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                const double xi = (i + jitter()) / n - 0.5, eta = (j + jitter()) / n - 0.5;
                const double q[3] = {p[0] + xi * a[0] + eta * b[0], p[1] + xi * a[1] + eta * b[1],
                                     p[2] + xi * a[2] + eta * b[2]};
                sum += parity(q, per);
            }
        return sum / (double(n) * n);
    };
    auto independent = [](const double p[3], const double a[3], const double b[3], const int64_t per[3]) {
        double prod = 1;
        for (int k = 0; k < 3; ++k) prod *= 1 - 2 * footprintOddFraction(p[k], a[k], b[k], per[k]);
        return 0.5 * (1 - prod);
    };
    double errRows = 0, errIndependent = 0, worst = 0;
    int general = 0;
    for (int f = 0; f < 16; ++f) {
        const bool segment = f < 3;
        const int64_t per[3] = {f % 5 == 3 ? 3 : 0, 0, f % 7 == 2 ? 5 : 0};
        double p[3], a[3], b[3];
        // Long edges of 0.5–4 cells per axis, short ones up to 0.9 cells: the
        // function's whole range (8 rows of 1/8, 16 faces).
        const double along = 0.5 + 3.5 * uni(rng), width = segment ? 0 : 0.9 * uni(rng);
        for (int k = 0; k < 3; ++k) {
            p[k] = 200 * uni(rng) - 100;
            a[k] = along * (2 * uni(rng) - 1) / std::sqrt(3.0);
            b[k] = width * (2 * uni(rng) - 1);
        }
        const double rows = parallelogramSolidCheckerFraction(p, a, b, per);
        if (!(rows == rows)) continue;  // declined (more faces than the cap): the fallback's business
        const double exact = brute(p, a, b, per);
        INFO("footprint " << f << ": rows " << rows << ", brute force " << exact);
        CHECK(rows >= 0);
        CHECK(rows <= 1);
        if (segment) {
            CHECK(std::abs(rows - exact) < 1e-4);
            continue;
        }
        errRows += std::abs(rows - exact);
        errIndependent += std::abs(independent(p, a, b, per) - exact);
        worst = std::max(worst, std::abs(rows - exact));
        ++general;
    }
    MESSAGE("solid checker, " << general << " footprints: mean error of exact rows " << errRows / general
                              << " (worst " << worst << "), of independent axes " << errIndependent / general);
    CHECK(general >= 8);
    CHECK(errRows < 0.1 * errIndependent);
    // Declined: non-finite input, too many faces along a row, too wide across.
    const int64_t none[3] = {0, 0, 0};
    const double p0[3] = {0.3, 0.4, 0.5}, a0[3] = {1, 1, 1}, b0[3] = {0.1, 0, 0};
    const double nan3[3] = {NAN, 0, 0}, inf3[3] = {HUGE_VAL, 0, 0}, long3[3] = {10, 10, 10};
    const double wideA[3] = {2, 0, 0}, wideB[3] = {0, 2, 0};
    CHECK(std::isnan(parallelogramSolidCheckerFraction(nan3, a0, b0, none)));
    CHECK(std::isnan(parallelogramSolidCheckerFraction(p0, inf3, b0, none)));
    CHECK(std::isnan(parallelogramSolidCheckerFraction(p0, long3, b0, none)));
    CHECK(std::isnan(parallelogramSolidCheckerFraction(p0, wideA, wideB, none)));
    // Far from the origin, where a double's spacing nears a cell, it declines
    // rather than walk faces it cannot tell apart (at 2⁵³ the spacing is 2:
    // a walk that steps by 1 would never arrive).
    const double far[3] = {0x1p53, 0.5, 0.5}, farA[3] = {4, 0.5, 0.5};
    CHECK(std::isnan(parallelogramSolidCheckerFraction(far, farA, b0, none)));
    CHECK(parallelogramSolidCheckerFraction(p0, a0, b0, none) == parallelogramSolidCheckerFraction(p0, a0, b0, none));
}

TEST_CASE("filteredOddFraction is finite and in [0, 1] for every width") {
    for (double x : {-1e9, -3.5, -1.0, 0.0, 0.999999, 1.0, 2.5, 1e7 + 0.5})
        for (double w : {0.0, 1e-300, 1e-13, 1e-6, 0.25, 1.0, 7.3, 1e6, 1e300, double(HUGE_VAL), double(NAN)}) {
            double f = filteredOddFraction(x, w);
            CHECK(std::isfinite(f));
            CHECK(f >= 0);
            CHECK(f <= 1);
        }
    // Whole periods average to exactly one half.
    CHECK(filteredOddFraction(0.3, 1.0) == doctest::Approx(0.5));
    CHECK(filteredOddFraction(0.3, 5.0) == doctest::Approx(0.5));
}

TEST_CASE("closedform solid checkerboard: the cell's parity inside one cell, the 1D mean across one face") {
    // Independent expectations: a footprint whose box lies inside one cell
    // sees a constant pattern, so its mean is the parity of ⌊x⌋ + ⌊y⌋ + ⌊z⌋;
    // a box that crosses faces of x only (∂p along x, the other axes inside
    // their cells) sees x's square wave, flipped where the other two cells'
    // parity is odd: the exact 1D fraction summed cell by cell (oddAreaFraction).
    auto cg = compile(testing::graphFromText(
        R"({"version": 1, "nodes": {"c": {"type": "checkerboard", "dimension": 3, "tex1": 0, "tex2": 1}},
            "outputs": [{"node": "c", "file": "c.exr"}]})"));
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> pos(-40, 40), unit(0, 1);
    struct Case {
        double p[3], dx[3], dy[3];
    };
    std::vector<Case> cases;
    for (int i = 0; i < 3000; ++i) {
        Case c{{pos(rng), pos(rng), pos(rng)}, {}, {}};
        const double w = std::pow(10.0, -4 + 3.5 * unit(rng));  // 1e-4 to ~0.3 cells
        if (i % 2) {
            for (int k = 0; k < 3; ++k) {
                c.dx[k] = w * (unit(rng) - 0.5);
                c.dy[k] = w * (unit(rng) - 0.5);
            }
        } else {
            c.dx[0] = 20 * w;  // along x only; may cross x's faces
        }
        cases.push_back(c);
    }
    // Beyond ±2³⁰ (left to the general code) and just inside it.
    cases.push_back({{3.0e9 + 0.5, 2.25, -7.5}, {0.01, 0, 0}, {0, 0.01, 0}});
    cases.push_back({{-1073741823.5, 1073741822.5, 0.5}, {0.01, 0, 0}, {0, 0, 0.01}});
    SampleBatch b;
    b.resize(cases.size());
    for (size_t i = 0; i < cases.size(); ++i) {
        b.p.x[i] = cases[i].p[0];
        b.p.y[i] = cases[i].p[1];
        b.p.z[i] = cases[i].p[2];
        b.dpdx.x[i] = float(cases[i].dx[0]);
        b.dpdx.y[i] = float(cases[i].dx[1]);
        b.dpdx.z[i] = float(cases[i].dx[2]);
        b.dpdy.x[i] = float(cases[i].dy[0]);
        b.dpdy.y[i] = float(cases[i].dy[1]);
        b.dpdy.z[i] = float(cases[i].dy[2]);
        b.pixel[i] = uint32_t(i);
        b.hit[i] = 1;
    }
    ProgramScratch scratch;
    cg->program->eval(b, scratch);
    ConstChannels out = cg->program->output(scratch, 0);
    int inside = 0, across = 0;
    for (size_t i = 0; i < cases.size(); ++i) {
        const double x = b.p.x[i], y = b.p.y[i], z = b.p.z[i];
        double e[3];
        const float* dx[3] = {&b.dpdx.x[i], &b.dpdx.y[i], &b.dpdx.z[i]};
        const float* dy[3] = {&b.dpdy.x[i], &b.dpdy.y[i], &b.dpdy.z[i]};
        for (int k = 0; k < 3; ++k) e[k] = 0.5 * (std::abs(double(*dx[k])) + std::abs(double(*dy[k])));
        auto cell = [](double v) { return std::floor(v); };
        const bool inX = cell(x - e[0]) == cell(x + e[0]), inY = cell(y - e[1]) == cell(y + e[1]),
                   inZ = cell(z - e[2]) == cell(z + e[2]);
        const double yz = std::fmod(std::abs(cell(y) + cell(z)), 2.0);
        INFO("case " << i << ": p = (" << x << ", " << y << ", " << z << "), box half-widths " << e[0] << ", "
                     << e[1] << ", " << e[2]);
        if (inX && inY && inZ) {
            ++inside;
            CHECK(out.c[0][i] == float(std::fmod(std::abs(cell(x) + cell(y) + cell(z)), 2.0)));
        } else if (inY && inZ && e[1] == 0 && e[2] == 0) {
            ++across;
            const double a = oddAreaFraction(x - e[0], x + e[0], 0, 1);
            CHECK(out.c[0][i] == doctest::Approx(yz == 1 ? 1 - a : a).epsilon(1e-5).scale(1));
        }
    }
    MESSAGE(inside << " footprints inside one cell, " << across << " across faces of x only");
    CHECK(inside > 1500);
    CHECK(across > 300);
}

TEST_CASE("trapezoidOddFraction: the square wave's mean over a parallelogram footprint, against brute force; stripeOddFraction equals it") {
    // Independent of the closed form: the mean of oddAt(x + a·ξ + b·η) over a
    // 1000 × 1000 midpoint grid of (ξ, η) in [−½, ½]² (10⁶ points). The grid
    // misplaces each edge by at most half a cell of the grid, so it is within
    // about (edges crossed + 1)/1000 of the true mean.
    std::mt19937 rng(1234);
    std::uniform_real_distribution<double> pos(-50, 50), logw(-3, 1.2);
    struct Fp {
        double x, a, b;
    };
    std::vector<Fp> cases = {{0.3, 0, 0},       {0.999, 1e-9, 0},  {1.2, 0.4, 0},     {1.2, 0, 0.4},
                             {0.5, 1, 1},       {2.0, 0.3, -0.3},  {-7.25, 2.5, 2.5}, {3.1, 40, 1e-9},
                             {-0.2, 1e-7, 1e-7}, {10.5, 0.01, 3.7}, {0.0, 70, 35},     {1e6 + 0.7, 0.6, 0.2}};
    for (int k = 0; k < 28; ++k) cases.push_back({pos(rng), std::pow(10, logw(rng)), -std::pow(10, logw(rng))});
    const int n = 1000;
    for (const Fp& c : cases) {
        double sum = 0;
        for (int j = 0; j < n; ++j) {
            const double eta = (j + 0.5) / n - 0.5;
            for (int i = 0; i < n; ++i) sum += oddAt(c.x + c.a * ((i + 0.5) / n - 0.5) + c.b * eta);
        }
        const double brute = sum / (double(n) * n), got = trapezoidOddFraction(c.x, c.a, c.b);
        INFO("x = " << c.x << ", a = " << c.a << ", b = " << c.b << ": " << got << " vs " << brute);
        CHECK(std::isfinite(got));
        CHECK(std::fabs(got - brute) <= (std::fabs(c.a) + std::fabs(c.b) + 2) / n);
    }
    // Limits with a closed form of their own: a zero footprint is the point
    // value; one axis zero is the box of the other's width (the bumpInt
    // integral); a footprint of whole periods along one axis averages to ½
    // whatever the other; huge or non-finite footprints are the mean ½.
    CHECK(trapezoidOddFraction(1.5, 0, 0) == 1);
    CHECK(trapezoidOddFraction(0.5, 0, 0) == 0);
    CHECK(trapezoidOddFraction(0.8, 0.6, 0) == doctest::Approx(filteredOddFraction(0.8, 0.3)).epsilon(1e-12));
    CHECK(trapezoidOddFraction(0.8, 2, 0.37) == doctest::Approx(0.5).epsilon(1e-12));
    CHECK(trapezoidOddFraction(0.8, 4, 0.37) == doctest::Approx(0.5).epsilon(1e-12));
    CHECK(trapezoidOddFraction(0.8, 64, 3.2) == doctest::Approx(0.5).epsilon(1e-9));
    for (double x : {-1e300, -1e15, -3.5, 0.0, 1.0, 2.5, 1e7 + 0.5, 1e300, double(NAN), double(HUGE_VAL)})
        for (double a : {0.0, 1e-300, 1e-13, 0.25, 1.0, 33.0, 1e6, 1e300, double(HUGE_VAL), double(NAN)})
            for (double b : {0.0, 1e-200, 0.5, 1e9, double(NAN)}) {
                const double f = trapezoidOddFraction(x, a, b);
                CHECK(std::isfinite(f));
                CHECK(f >= 0);
                CHECK(f <= 1);
                CHECK(stripeOddFraction(x, a, b) == float(f));
            }
    // stripeOddFraction (the stripes', rings' and wood's closed form): where
    // the box [x − e, x + e] lies in one cell (equal floors at both ends, by
    // std::floor) the cell's parity, elsewhere trapezoidOddFraction's float.
    std::uniform_real_distribution<double> unit(0, 1);
    int inside = 0;
    for (int k = 0; k < 20000; ++k) {
        double x = pos(rng);
        if (k % 4 == 0) x = std::round(x);  // on an edge
        if (k % 97 == 0) x = (k % 2 ? 1 : -1) * (0x1p30 - unit(rng));  // near the inline test's range
        const double a = std::pow(10, -6 + 6 * unit(rng)) * (unit(rng) - 0.5), b = a * (unit(rng) - 0.5);
        const double e = 0.5 * (std::abs(a) + std::abs(b));
        const bool one = std::floor(x - e) == std::floor(x + e);
        inside += one;
        const float want = one ? float(std::fmod(std::abs(std::floor(x)), 2.0)) : float(trapezoidOddFraction(x, a, b));
        INFO("x = " << x << ", a = " << a << ", b = " << b);
        CHECK(stripeOddFraction(x, a, b) == want);
    }
    CHECK(inside > 5000);
    CHECK(inside < 19000);
}

TEST_CASE("aamode none picks tex1 on even cells and tex2 on odd cells") {
    std::vector<float> got = evalCheckerboard("none", {{0.5, 0.5, 0, 0, 0, 0}, {1.5, 0.5, 0, 0, 0, 0},
                                                       {1.5, 1.5, 0, 0, 0, 0}, {-0.5, 0.5, 0, 0, 0, 0}});
    CHECK(got[0] == 0);
    CHECK(got[1] == 1);
    CHECK(got[2] == 0);
    CHECK(got[3] == 1);
}

TEST_CASE("on the receding plane, closedform and supersample have lower RMSE against the reference than none") {
    auto ref = testing::bakeFloat(testing::recedingPlane("none"), true, 256);
    double eNone = testing::rmse(testing::bakeFloat(testing::recedingPlane("none")), ref);
    double eClosed = testing::rmse(testing::bakeFloat(testing::recedingPlane("closedform")), ref);
    double eSuper = testing::rmse(testing::bakeFloat(testing::recedingPlane("supersample")), ref);
    MESSAGE("receding plane 160x120, RMSE vs --reference --spp 256: none " << eNone << ", closedform " << eClosed
                                                                          << ", supersample (4x4) " << eSuper);
    CHECK(eClosed < eNone);
    CHECK(eSuper < eNone);
}

TEST_CASE("supersample converges toward the reference as its sample count grows") {
    auto ref = testing::bakeFloat(testing::recedingPlane("none"), true, 1024);
    double previous = 1e9;
    for (int strata : {1, 2, 4, 8}) {
        double e = testing::rmse(testing::bakeFloat(testing::recedingPlane("supersample", 160, 120, strata)), ref);
        MESSAGE("supersample " << strata << "x" << strata << ": RMSE " << e);
        CHECK(e < previous);
        previous = e;
    }
}

TEST_CASE("--reference converges as --spp grows") {
    auto truth = testing::bakeFloat(testing::recedingPlane("none"), true, 4096);
    double previous = 1e9;
    for (int spp : {1, 4, 16, 64, 256}) {
        double e = testing::rmse(testing::bakeFloat(testing::recedingPlane("none"), true, spp), truth);
        MESSAGE("reference spp " << spp << ": RMSE vs spp 4096 " << e);
        CHECK(e < previous);
        previous = e;
    }
    // Stratified sampling of edges converges about as N^-3/4: spp 256 must be
    // far closer than spp 1.
    CHECK(previous < 0.1 * testing::rmse(testing::bakeFloat(testing::recedingPlane("none"), true, 1), truth));
}

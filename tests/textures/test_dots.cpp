// The dots node (src/textures/dots.cpp): its closed form against brute-force
// coverage of the footprint and the reference, its cell table, its mean.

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

/// Brute force, independent of the closed form: the point-sampled dots
/// (aamode none) averaged over n × n points spread evenly over the
/// footprint's parallelogram (pixel offsets in [−½, ½]² along the two
/// differentials of f = {s, t, ∂s/∂x, ∂s/∂y, ∂t/∂x, ∂t/∂y}).
double bruteDotsCoverage(const std::array<double, 6>& f, int n) {
    std::vector<std::array<double, 6>> points;
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
            const double x = (a + 0.5) / n - 0.5, y = (b + 0.5) / n - 0.5;
            points.push_back({f[0] + x * f[2] + y * f[3], f[1] + x * f[4] + y * f[5], 0, 0, 0, 0});
        }
    const auto pts = evalCheckerboard("none", points, "dots");
    double brute = 0;
    for (float v : pts) brute += v;
    return brute / double(pts.size());
}

}  // namespace

namespace {

std::string dotsGraph(const std::string& aamode, double cells, int res, bool camera) {
    return R"({"version": 1, "resolution": [)" + std::to_string(res) + ", " + std::to_string(res * 3 / 4) + "], " +
           (camera ? R"("camera": {"type": "perspective", "eye": [0, 0, 1], "look_at": [0, 8, 0.3], "up": [0, 0, 1], "fov": 50},
                        "background": 0.5, )"
                   : "") +
           R"("nodes": {"d": {"type": "dots", "aamode": ")" + aamode +
           R"(", "mapping": {"type": "mapping", "kind": "uv", "uscale": )" + std::to_string(cells) +
           R"(, "vscale": )" + std::to_string(cells) + R"(}}}, "outputs": [{"node": "d", "file": "d.exr", "dtype": "float"}]})";
}

}  // namespace

TEST_CASE("dots closedform: nearer the reference than none and than 2x2 supersampling, at a fraction of the cost") {
    // Expected values come from the reference (--reference, 256 stratified
    // point samples per pixel), not from the closed form itself.
    for (bool camera : {false, true}) {
        const std::string none = dotsGraph("none", camera ? 1 : 30, 160, camera);
        auto ref = testing::bakeFloat(none, true, 256);
        const double eNone = testing::rmse(testing::bakeFloat(none), ref);
        const double eClosed = testing::rmse(testing::bakeFloat(dotsGraph("closedform", camera ? 1 : 30, 160, camera)), ref);
        std::string super2 = dotsGraph("supersample", camera ? 1 : 30, 160, camera);
        super2.replace(super2.find("\"supersample\""), 13, "\"supersample\", \"strata\": 2");
        const double eSuper2 = testing::rmse(testing::bakeFloat(super2), ref);
        MESSAGE(std::string(camera ? "receding plane" : "flat bake") << ", RMSE vs --reference --spp 256: none " << eNone
                                                         << ", closedform " << eClosed << ", supersample 2x2 " << eSuper2);
        CHECK(eClosed < eNone / 2);
        CHECK(eClosed < eSuper2);
    }
}

TEST_CASE("dots closedform: a point footprint is the point value, a footprint over many cells is the pattern's mean") {
    // Zero differentials (a 1×1 bake of a huge flat square still has some;
    // the resolution makes them tiny): the closed form equals aamode none.
    const auto point = testing::bakeFloat(dotsGraph("none", 3, 400, false));
    const auto closed = testing::bakeFloat(dotsGraph("closedform", 3, 400, false));
    double differ = 0;
    for (size_t i = 0; i < point.size(); ++i) differ += std::abs(double(point[i]) - closed[i]) > 0.5;
    CHECK(differ / double(point.size()) < 0.01);  // only pixels on a dot's edge may differ
    // Footprints of many cells: every pixel the mean, which the average of a
    // point-sampled bake over 200 × 150 cells estimates independently.
    const auto wide = testing::bakeFloat(dotsGraph("closedform", 200 * 40, 8, false));
    const auto fine = testing::bakeFloat(dotsGraph("none", 200, 1600, false));
    double mean = 0;
    for (float v : fine) mean += v;
    mean /= double(fine.size());
    for (float v : wide) CHECK(v == doctest::Approx(wide[0]));
    MESSAGE("dots: closed-form mean " << wide[0] << ", point-sampled average over 30000 cells " << mean);
    CHECK(std::abs(wide[0] - mean) < 0.005);
}

TEST_CASE("dots closedform over footprints from a quarter of a cell to two cells, against brute force") {
    // From a quarter cell to one the closed form cuts the footprint into 2 × 2
    // pieces (of a quarter cell, then of half a cell); from one cell to two it
    // blends that into the pattern's mean. Brute force: the point-sampled dots
    // over 96 × 96 points spread evenly over the parallelogram, independent
    // of the closed form. Half-extents (½(|∂s/∂x| + |∂s/∂y|)), sheared and
    // skewed, 80 in each range; the pattern's mean (what a footprint over very
    // many cells sees) for scale.
    std::mt19937 rng(29);
    std::uniform_real_distribution<double> pos(-30, 30), unit(-1, 1), size(0.5, 3);
    std::vector<std::array<double, 6>> samples;
    int inRange[2] = {0, 0};
    auto extentOf = [](const std::array<double, 6>& f) {
        return std::max(0.5 * (std::abs(f[2]) + std::abs(f[3])), 0.5 * (std::abs(f[4]) + std::abs(f[5])));
    };
    while (samples.size() < 160) {
        const double w = size(rng);
        const std::array<double, 6> f = {pos(rng), pos(rng), w * unit(rng), w * unit(rng), w * unit(rng), w * unit(rng)};
        const double e = extentOf(f);
        const int range = e >= 0.25 && e < 1 ? 0 : e >= 1 && e <= 2 ? 1 : -1;
        if (range >= 0 && inRange[range] < 80) {
            ++inRange[range];
            samples.push_back(f);
        }
    }
    const auto closed = evalCheckerboard("closedform", samples, "dots");
    double sum[2] = {0, 0}, worst[2] = {0, 0}, sumMean[2] = {0, 0};
    for (size_t i = 0; i < samples.size(); ++i) {
        const auto& f = samples[i];
        const double brute = bruteDotsCoverage(f, 96);
        CHECK(std::isfinite(closed[i]));
        CHECK(closed[i] >= 0);
        CHECK(closed[i] <= 1);
        const int r = extentOf(f) < 1 ? 0 : 1;
        sum[r] += std::abs(closed[i] - brute);
        worst[r] = std::max(worst[r], std::abs(closed[i] - brute));
        sumMean[r] += std::abs(0.1504 - brute);  // the pattern's mean (the test below measures it)
    }
    for (int r = 0; r < 2; ++r) {
        const double mean = sum[r] / 80, meanOfMean = sumMean[r] / 80;
        MESSAGE("dots closedform vs brute force, 80 footprints of " << std::string(r ? "1-2" : "0.25-1") << " cells: mean "
                                                                     << mean << ", largest " << worst[r]
                                                                     << "; the pattern's mean alone: " << meanOfMean);
        CHECK(mean < (r ? meanOfMean / 2 : 0.01));
    }
}

TEST_CASE("dots closedform: the batch's table of dotted cells gives the per-piece search's bits") {
    // The closed form answers a batch from a table of which cells hold a
    // dot, kept where both periods are at most 256; without it (a longer
    // period) each piece searches its cells one by one. A period of 512
    // cells draws exactly the default pattern (the noise sees a cell c as
    // (c mod 512) & 255 and its neighbour ((c mod 512) + 1) & 255, which is
    // c & 255 and (c + 1) & 255, as with no period), so the two routes must
    // give the same bits over every kind of footprint: inside a cell,
    // across 2 and 3 cells, cut into pieces, blended into the mean.
    std::mt19937 rng(41);
    std::uniform_real_distribution<double> pos(-700, 700), unit(-1, 1), expo(-4, 1.3);
    std::vector<std::array<double, 6>> samples;
    for (int k = 0; k < 20000; ++k) {
        const double w = std::pow(10.0, expo(rng));
        std::array<double, 6> f = {pos(rng), pos(rng), w * unit(rng), w * unit(rng), w * unit(rng), w * unit(rng)};
        if (k % 10 == 1) f[3] = f[5] = 0;  // one axis zero
        if (k % 10 == 2) f[0] = std::round(f[0]) + 0.5, f[1] = std::round(f[1]) - 0.5;  // centred on a cell corner
        samples.push_back(f);
    }
    const auto table = evalCheckerboard("closedform", samples, "dots");
    const auto search = evalCheckerboard("closedform", samples, "dots", R"(, "period": [512, 512, 0])");
    size_t differ = 0, partial = 0;
    for (size_t i = 0; i < samples.size(); ++i) {
        differ += std::memcmp(&table[i], &search[i], sizeof(float)) != 0;
        partial += table[i] > 0 && table[i] < 1;
    }
    CHECK(differ == 0);
    CHECK(partial > 2000);  // edges, pieces and blends, not only whole cells
}

TEST_CASE("dots: the pattern's mean over any period, from a count of its cells; a 10^12-cell period does not hang") {
    // A footprint over very many cells sees the mean: the share of cells
    // holding a dot (the noise at the cell's centre > 0) times the dot's
    // area, π·0.35². Expected from counting every cell of a 1000 × 700
    // period directly. A period of 10¹² × 10¹² cells (the largest allowed)
    // differs from the lattice's own 256 only in one cell in 10¹² per axis,
    // so its mean is the 256 period's to ~10⁻¹²; counting its cells one by
    // one would take forever.
    const auto& lattice = noiseLattice(0, NoiseVariant::Perlin);
    auto counted = [&](int64_t ps, int64_t pt) {
        NoisePeriod period;
        period.x = ps;
        period.y = pt;
        int64_t dotted = 0;
        for (int64_t j = 0; j < pt; ++j)
            for (int64_t i = 0; i < ps; ++i) dotted += noise(lattice, i + .5, j + .5, .5, period) > 0;
        return double(dotted) / double(ps * pt) * M_PI * 0.35 * 0.35;
    };
    const std::vector<std::array<double, 6>> huge = {{3.5, -2.25, 400, 30, -20, 500}};  // ~450 cells across
    auto meanOf = [&](const std::string& period) {
        return evalCheckerboard("closedform", huge, "dots", R"(, "period": )" + period)[0];
    };
    const float m1000 = meanOf("[1000, 700, 0]"), m256 = meanOf("[0, 0, 0]"), m12 = meanOf("[1e12, 1e12, 0]");
    MESSAGE("dots' mean: period 256 " << m256 << ", 1000 x 700 " << m1000 << ", 1e12 " << m12);
    CHECK(m1000 == doctest::Approx(counted(1000, 700)).epsilon(1e-6));
    CHECK(m256 == doctest::Approx(counted(256, 256)).epsilon(1e-6));
    CHECK(m12 == doctest::Approx(m256).epsilon(1e-6));
    CHECK(m1000 != m256);  // the periods do draw different patterns
}

TEST_CASE("dots closedform against brute-force coverage of the footprint, degenerate footprints included") {
    // Brute force: bruteDotsCoverage over 64 × 64 points of the footprint.
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> pos(-20, 20), unit(-1, 1);
    // Candidates, kept mostly where the footprint's corners disagree (it
    // straddles a dot's edge, where the closed form has work to do).
    std::vector<std::array<double, 6>> candidates, samples;
    for (int k = 0; k < 6000; ++k) {
        const double scale = k % 4 ? 0.06 : 0.2;  // small footprints, and some of a fifth of a cell
        std::array<double, 6> f = {pos(rng), pos(rng), scale * unit(rng), scale * unit(rng), scale * unit(rng),
                                   scale * unit(rng)};
        if (k % 10 == 1) f[3] = f[5] = 0;                       // one axis zero
        if (k % 10 == 2) f[3] = 0.5 * f[2], f[5] = 0.5 * f[4];  // both axes parallel
        candidates.push_back(f);
    }
    std::vector<std::array<double, 6>> corners;
    for (const auto& f : candidates)
        for (double x : {-0.5, 0.5})
            for (double y : {-0.5, 0.5}) corners.push_back({f[0] + x * f[2] + y * f[3], f[1] + x * f[4] + y * f[5], 0, 0, 0, 0});
    const auto cornerValues = evalCheckerboard("none", corners, "dots");
    int interior = 0;
    for (size_t k = 0; k < candidates.size() && samples.size() < 400; ++k) {
        const float* c = &cornerValues[4 * k];
        const bool straddles = !(c[0] == c[1] && c[1] == c[2] && c[2] == c[3]);
        if (straddles || interior++ < 50) samples.push_back(candidates[k]);
    }
    const auto closed = evalCheckerboard("closedform", samples, "dots");
    double worst = 0, sum = 0;
    int edges = 0, small = 0, within = 0;
    for (size_t i = 0; i < samples.size(); ++i) {
        const auto& f = samples[i];
        const double brute = bruteDotsCoverage(f, 64);
        INFO("footprint " << i << ": " << f[0] << " " << f[1] << " " << f[2] << " " << f[3] << " " << f[4] << " " << f[5]
                           << ", closed form " << closed[i] << ", brute force " << brute);
        REQUIRE(std::isfinite(closed[i]));
        CHECK(closed[i] >= 0);
        CHECK(closed[i] <= 1);
        if (brute > 0 && brute < 1) ++edges;  // the footprint straddles an edge
        worst = std::max(worst, std::abs(closed[i] - brute));
        sum += std::abs(closed[i] - brute);
        const double extent = 0.5 * std::max(std::abs(f[2]) + std::abs(f[3]), std::abs(f[4]) + std::abs(f[5]));
        if (extent < 0.07) {
            ++small;
            within += std::abs(closed[i] - brute) < 0.03;
        }
        // Every footprint within 0.1: the worst are thin ones lying along a
        // dot's edge, where its curvature is more than the edge shift models.
        CHECK(std::abs(closed[i] - brute) < 0.1);
    }
    MESSAGE("dots coverage vs brute force over 400 footprints (" << edges << " on an edge): mean "
                                                                  << sum / samples.size() << ", largest " << worst << "; "
                                                                  << within << " of " << small << " small ones within 0.03");
    CHECK(edges > 200);
    CHECK(sum / samples.size() < 0.01);
    CHECK(within >= 0.95 * small);  // footprints small against the dot: nearly always within 0.03
    // Huge and non-finite footprints: finite, in [0, 1].
    const auto odd = evalCheckerboard("closedform", {{0.3, 0.2, 1e30, 0, 0, 1e30}, {0.3, 0.2, NAN, 0, 0, 0},
                                                     {0.3, 0.2, INFINITY, 0, 0, 0}, {1e12, 3, 0.01, 0, 0, 0.01}}, "dots");
    for (float v : odd) {
        CHECK(std::isfinite(v));
        CHECK(v >= 0);
        CHECK(v <= 1);
    }
}

// The checkerboard's antialiasing modes against independent ground truths.

#include <doctest/doctest.h>

#include <random>

#include "helpers.h"
#include "textures/pattern.h"

using namespace texbake;

namespace {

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

/// Evaluates a compiled float checkerboard (tex1 = 0, tex2 = 1: the value is
/// the weight of tex2) at samples with the given (u, v) and differentials.
std::vector<float> evalCheckerboard(const std::string& aamode, const std::vector<std::array<double, 6>>& samples) {
    auto cg = compile(testing::graphFromText(
        R"({"version": 1, "nodes": {"c": {"type": "checkerboard", "tex1": 0, "tex2": 1, "aamode": ")" + aamode +
        R"("}}, "outputs": [{"node": "c", "file": "c.exr"}]})"));
    SampleBatch b;
    b.resize(samples.size());
    for (size_t i = 0; i < samples.size(); ++i) {
        auto& s = samples[i];
        b.u[i] = s[0];
        b.v[i] = s[1];
        b.dudx[i] = float(s[2]);
        b.dudy[i] = float(s[3]);
        b.dvdx[i] = float(s[4]);
        b.dvdy[i] = float(s[5]);
        b.p.x[i] = s[0];
        b.p.y[i] = s[1];
        b.p.z[i] = 0;
        b.pixel[i] = uint32_t(i);
        b.hit[i] = 1;
    }
    ProgramScratch scratch;
    cg->program.eval(b, scratch);
    ConstChannels out = cg->program.output(scratch, 0);
    return std::vector<float>(out.c[0], out.c[0] + samples.size());
}

}  // namespace

TEST_CASE("closedform checkerboard equals the exact box-filter integral over the footprint") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> pos(-20, 20), width(-3, 3);
    std::vector<std::array<double, 6>> samples;
    for (int i = 0; i < 2000; ++i) {
        double w = std::pow(10.0, width(rng));  // widths from 1e-3 to 1e3
        std::uniform_real_distribution<double> d(-w, w);
        samples.push_back({pos(rng), pos(rng), d(rng), d(rng), d(rng), d(rng)});
    }
    // The hard case of pbrt-v3 (0/0): one width zero, the other crossing an edge.
    samples.push_back({0.3, 1.0, 0.0, 0.0, 0.2, 0.0});
    samples.push_back({2.0, 0.5, 0.5, 0.0, 0.0, 0.0});
    samples.push_back({2.0, 3.0, 0.0, 0.0, 0.0, 0.0});
    std::vector<float> got = evalCheckerboard("closedform", samples);
    for (size_t i = 0; i < samples.size(); ++i) {
        auto& s = samples[i];
        // The box is the bounding box of the pixel footprint: half-widths ½(|∂/∂x| + |∂/∂y|).
        double ds = 0.5 * (std::abs(float(s[2])) + std::abs(float(s[3])));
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

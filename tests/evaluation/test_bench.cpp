// The speed-against-error machinery of `texbake bench`, at small sizes: the
// orderings the bench reports must hold, and the reference's self-check must
// be below every error reported.

#include <doctest/doctest.h>

#include "evaluation/speed_error.h"
#include "helpers.h"

using namespace texbake;

namespace {

BenchScene benchAt(const std::string& scene, int w, int h) {
    Graph g = Graph::load(testing::sourcePath("data/bench/" + scene + ".json"));
    BenchOptions o;
    o.runs = 1;
    o.width = w;
    o.height = h;
    o.maxRefSpp = 1024;
    return benchScene(g, o);
}

double errorOf(const BenchScene& s, const std::string& method) {
    for (auto& r : s.rows)
        if (r.method == method) return r.rmse;
    FAIL("no method " << method);
    return 0;
}

void report(const BenchScene& s) {
    std::string line = s.name + ": reference " + std::to_string(s.refSpp) + " spp, self " + std::to_string(s.refSelfRmse);
    for (auto& r : s.rows) line += "; " + r.method + " " + std::to_string(r.rmse);
    MESSAGE(line);
    for (auto& r : s.rows) CHECK(s.refSelfRmse < r.rmse);
}

}  // namespace

TEST_CASE("bench: on the checkerboard scene closedform and supersample both beat none") {
    BenchScene s = benchAt("checker_horizon", 96, 72);
    report(s);
    CHECK(errorOf(s, "closedform") < errorOf(s, "aamode none"));
    CHECK(errorOf(s, "supersample 4x4") < errorOf(s, "aamode none"));
}

TEST_CASE("bench: on the image scene EWA has the lowest RMSE") {
    BenchScene s = benchAt("image_minified", 96, 72);
    report(s);
    double ewa = errorOf(s, "ewa, maxanisotropy 8");
    for (const char* f : {"point", "bilinear", "trilinear"}) CHECK(ewa < errorOf(s, f));
}

TEST_CASE("bench: on the windy scene the octave clamp beats no clamp") {
    BenchScene s = benchAt("windy_plane", 128, 96);
    report(s);
    CHECK(errorOf(s, "octave clamp") < errorOf(s, "no clamp"));
}

TEST_CASE("bench: methods follow the nodes a scene has") {
    auto names = [](const char* scene) {
        std::vector<std::string> v;
        for (auto& m : benchMethods(Graph::load(testing::sourcePath(std::string("data/bench/") + scene + ".json"))))
            v.push_back(m.label);
        return v;
    };
    CHECK(names("checker_horizon") ==
          std::vector<std::string>{"aamode none", "closedform", "supersample 2x2", "supersample 4x4", "supersample 8x8"});
    CHECK(names("windy_plane") == std::vector<std::string>{"octave clamp", "octave filter", "no clamp"});
    CHECK(names("marble_sphere") ==
          std::vector<std::string>{"octave clamp", "octave filter", "no clamp", "adaptive", "antialias filter 4x4",
                                   "antialias point 4x4", "antialias point 4x4 look"});
    CHECK(names("image_minified").size() == 6);
}

TEST_CASE("bench: on the grazing cylinder, the 60-degree stripes and the solid-checker tunnel the closed form beats 4x4 supersampling") {
    // The closed form is exact over the pixel's parallelogram (to first order
    // in the footprint), so only the footprint's curvature is left to it; 16
    // point samples still miss edges inside the pixel.
    for (const char* scene : {"rings_cylinder", "stripes_60deg", "checker3d_cylinder"}) {
        BenchScene s = benchAt(scene, 96, 72);
        report(s);
        CHECK(errorOf(s, "closedform") < errorOf(s, "supersample 4x4"));
        CHECK(errorOf(s, "closedform") < errorOf(s, "aamode none") / 2);
    }
}

TEST_CASE("bench: on a hard-edged ramp of noise, point samples inside antialias beat every filter inside") {
    // The ramp is nonlinear: a filtered height (clamped or averaged octaves)
    // is not the mean of the colour; only point samples averaged after the
    // ramp converge on the reference (which is exactly that, at more samples).
    BenchScene s = benchAt("ramp_fbm_plane", 96, 72);
    report(s);
    const double point = errorOf(s, "antialias point 4x4");
    for (const char* m : {"octave clamp", "octave filter", "no clamp", "antialias filter 4x4"}) CHECK(point < 0.5 * errorOf(s, m));
}

TEST_CASE("docs/format.md's antialias figures are docs/bench.json's (they were typed by hand and went stale)") {
    // The committed bench output (texbake bench's --json, docs/accuracy.md)
    // is the source; the page quotes three RMSEs of ramp_fbm_plane to 3 decimals.
    const auto bench = nlohmann::json::parse(testing::slurp(testing::sourcePath("docs/bench.json")));
    std::map<std::string, double> rmse;
    for (const auto& sc : bench["scenes"])
        if (sc["scene"] == "ramp_fbm_plane")
            for (const auto& m : sc["methods"]) rmse[m["method"].get<std::string>()] = m["rmse"].get<double>();
    REQUIRE(rmse.count("octave clamp"));
    REQUIRE(rmse.count("octave filter"));
    REQUIRE(rmse.count("antialias point 4x4"));
    auto fixed3 = [](double v) {
        char b[32];
        std::snprintf(b, sizeof b, "%.3f", v);
        return std::string(b);
    };
    std::string page = testing::slurp(testing::sourcePath("docs/format.md"));
    for (char& c : page)
        if (c == '\n') c = ' ';
    const std::string sentence = "the octave clamp is " + fixed3(rmse["octave clamp"]) +
                                 " RMSE from the reference and the octave filter " + fixed3(rmse["octave filter"]) +
                                 "; `antialias` with point samples inside reaches " + fixed3(rmse["antialias point 4x4"]) +
                                 " at 4×4";
    INFO(sentence);
    CHECK(page.find(sentence) != std::string::npos);
}

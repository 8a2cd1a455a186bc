// Wood's rings (src/textures/stripes_rings_wood.cpp) against libm's formula.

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

TEST_CASE("wood's rings on a cylinder: the ring coordinate r + wobble·sin(waves·θ + z), against libm's formula") {
    // Expected values: the pattern written out here with libm (std::hypot,
    // std::atan2, std::sin) at each pixel's mapped point as probe reports
    // it: tex2 (1) where ⌊r + wobble·sin(waves·atan2(y, x) + z)⌋ is odd, tex1
    // (0) where even; grain 0, point-sampled. The bake computes the angle
    // and the wobble with core/trig.h's polynomials in vectorised loops,
    // within a few ulp of libm: only a coordinate within 1e-9 of a whole
    // number could come out on the other side, and those pixels are skipped.
    // Hard outline: every pixel the point sample at its centre, as probe's.
    const std::string graph = R"({"version": 1, "resolution": [96, 72],
        "surface": {"shape": "cylinder", "radius": 0.6, "zmin": -1.2, "zmax": 1.2, "outline": "hard"},
        "camera": {"type": "perspective", "eye": [3.2, -2.6, 1.1], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov": 45},
        "nodes": {"w": {"type": "wood", "tex1": 0, "tex2": 1, "wobble": 0.3, "waves": 5, "grain": 0, "aamode": "none",
                        "mapping": {"type": "mapping", "kind": "solid",
                                    "transform": [{"rotate": {"angle": 80, "axis": [0, 1, 0]}}, {"scale": 4}]}}},
        "outputs": [{"node": "w", "file": "w.exr"}]})";
    int channels = 0;
    const std::vector<float> baked = testing::bakeFloat(graph, false, 64, 0, &channels);
    REQUIRE(channels == 1);  // tex1 and tex2 are numbers: a float texture
    auto cg = texbake::compile(testing::graphFromText(graph));
    size_t compared = 0, skipped = 0, odd = 0;
    for (int y = 0; y < 72; ++y)
        for (int x = 0; x < 96; ++x) {
            const texbake::ProbeSample s = texbake::probePixel(*cg, x, y);
            if (!s.hit) continue;
            REQUIRE(s.mappings.size() == 1);
            const texbake::Vec3 q = s.mappings[0].p;
            const double c = std::hypot(q.x, q.y) + 0.3 * std::sin(5 * std::atan2(q.y, q.x) + q.z);
            if (std::abs(c - std::round(c)) < 1e-9) {
                ++skipped;
                continue;
            }
            const float want = std::fmod(std::floor(c), 2.0) != 0 ? 1.0f : 0.0f;
            INFO("pixel " << x << ", " << y << ": ring coordinate " << c);
            CHECK(s.value[0] == want);
            CHECK(baked[size_t(y) * 96 + x] == want);
            ++compared;
            odd += want == 1.0f;
        }
    MESSAGE(compared << " pixels on the cylinder, " << odd << " of them in odd rings, " << skipped << " skipped");
    CHECK(compared > 1000);
    CHECK(odd > compared / 4);  // both kinds of ring in view
    CHECK(odd < compared * 3 / 4);
}

// The bake's determinism: the same bits for any thread count and tile size.

#include <doctest/doctest.h>

#include "helpers.h"

using namespace texbake;

TEST_CASE("bake output is bit-identical for any thread count and tile size") {
    // The sphere in tileSize squares (64, 17, 128); the plane in full-width
    // bands of 64²/width rows, at least one (at 512 wide: 8, 1 and 32 rows,
    // and 19 for tile size 100, whose last band is short), the horizon
    // crossing some.
    for (const char* example : {"sphere_swatch", "windy_plane"}) {
        CAPTURE(example);
        std::string g = testing::slurp(testing::sourcePath(std::string("data/examples/") + example + ".json"));
        auto a = testing::bakeFloat(g, false, 1, 1, nullptr, 64);
        CHECK(a == testing::bakeFloat(g, false, 1, 2, nullptr, 17));
        CHECK(a == testing::bakeFloat(g, false, 1, 3, nullptr, 128));
        CHECK(a == testing::bakeFloat(g, false, 1, 2, nullptr, 100));
    }
    auto ra = testing::bakeFloat(testing::recedingPlane("none", 64, 48), true, 16, 1, nullptr, 64);
    auto rb = testing::bakeFloat(testing::recedingPlane("none", 64, 48), true, 16, 2, nullptr, 9);
    CHECK(ra == rb);
}

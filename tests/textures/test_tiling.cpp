// `period`: a bake spanning whole periods tiles. The check is the definition
// of tiling itself: in a bake over two periods per axis the left half must
// equal the right half and the top half the bottom (the 2×2 tiling of one
// period is the bake of two). Without the period the same comparison must
// fail, so the check can tell a tiling pattern from one that is not.

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "helpers.h"

namespace {

struct Case {
    const char* name;
    std::string node;  ///< with PERIOD where the period goes
    bool solid;        ///< a solid mapping (scale P) rather than uv (uscale = vscale = P)
    int period;
    bool tilesInY;     ///< marble's stripes run along y: it tiles along x only
    double tolerance;  ///< noise: float rounding of p vs p + P; patterns: exact
};

std::string graph(const Case& c, int cells, int res, bool withPeriod) {
    std::string node = c.node;
    const std::string per = withPeriod ? "[" + std::to_string(c.period) + ", " + std::to_string(c.period) + ", " +
                                             (c.solid ? std::to_string(c.period) : "0") + "]"
                                       : "[0, 0, 0]";
    node.replace(node.find("PERIOD"), 6, per);
    const std::string mapping =
        c.solid ? R"({"type": "mapping", "kind": "solid", "transform": [{"scale": )" + std::to_string(cells) + "}]}"
                : R"({"type": "mapping", "kind": "uv", "uscale": )" + std::to_string(cells) +
                      R"(, "vscale": )" + std::to_string(cells) + "}";
    node.replace(node.find("MAPPING"), 7, mapping);
    return R"({"version": 1, "resolution": [)" + std::to_string(res) + ", " + std::to_string(res) +
           R"(], "nodes": {"n": )" + node + R"(}, "outputs": [{"node": "n", "file": "n.exr", "dtype": "float"}]})";
}

/// The largest difference between the two halves of a bake over two periods
/// per axis: left against right (and top against bottom if asked). Equal
/// halves are what tiling means: the texture repeats after one period.
double tilingError(const Case& c, bool withPeriod) {
    const int W = 40;
    int ch = 1;
    const auto two = testing::bakeFloat(graph(c, 2 * c.period, 2 * W, withPeriod), false, 64, 0, &ch);
    auto at = [&](int x, int y, int k) { return double(two[(size_t(y) * 2 * W + x) * ch + k]); };
    double worst = 0;
    for (int y = 0; y < 2 * W; ++y)
        for (int x = 0; x < W; ++x)
            for (int k = 0; k < ch; ++k) {
                worst = std::max(worst, std::abs(at(x, y, k) - at(x + W, y, k)));
                if (c.tilesInY) worst = std::max(worst, std::abs(at(y, x, k) - at(y, x + W, k)));
            }
    return worst;
}

}  // namespace

TEST_CASE("period: checkerboard, dots, windy, wrinkled, marble and fbm bakes tile 2x2 with no seam") {
    const Case cases[] = {
        {"checkerboard, odd period, aamode none", R"({"type": "checkerboard", "aamode": "none", "mapping": MAPPING, "period": PERIOD})", false, 5, true, 0},
        {"checkerboard, odd period, closedform", R"({"type": "checkerboard", "mapping": MAPPING, "period": PERIOD})", false, 5, true, 1e-6},
        {"checkerboard 3D, odd period", R"({"type": "checkerboard", "dimension": 3, "aamode": "none", "mapping": MAPPING, "period": PERIOD})", true, 3, true, 0},
        {"dots, aamode none", R"({"type": "dots", "aamode": "none", "mapping": MAPPING, "period": PERIOD})", false, 4, true, 0},
        {"dots, closedform", R"({"type": "dots", "mapping": MAPPING, "period": PERIOD})", false, 4, true, 1e-5},
        {"fbm", R"({"type": "fbm", "mapping": MAPPING, "period": PERIOD})", true, 4, true, 2e-4},
        {"wrinkled", R"({"type": "wrinkled", "mapping": MAPPING, "period": PERIOD})", true, 4, true, 2e-4},
        {"windy", R"({"type": "windy", "mapping": MAPPING, "period": PERIOD})", true, 10, true, 2e-4},
        {"marble (along x)", R"({"type": "marble", "mapping": MAPPING, "period": PERIOD})", true, 4, false, 2e-4},
    };
    for (const Case& c : cases) {
        INFO(std::string(c.name));
        const double tiled = tilingError(c, true), open = tilingError(c, false);
        MESSAGE(std::string(c.name) << ": largest difference between the halves of the two-period bake: " << tiled
                       << " with the period, " << open << " without");
        CHECK(tiled <= c.tolerance);
        CHECK(open > 0.05);  // the comparison can fail: without the period these do not tile
    }
}

TEST_CASE("period on rings and wood is an error that says why, a checkerboard period must be whole cells") {
    auto err = [](const std::string& node) {
        try {
            testing::bakeFloat(R"({"version": 1, "resolution": [2, 2], "nodes": {"n": )" + node +
                               R"(}, "outputs": [{"node": "n", "file": "n.exr"}]})");
        } catch (const std::exception& e) {
            return std::string(e.what());
        }
        return std::string("(no error)");
    };
    CHECK(err(R"({"type": "rings", "period": [4, 4, 0]})").find("/nodes/n/period: rings takes no period: its rings are "
                                                                  "centred on the z axis, so it cannot repeat") !=
          std::string::npos);
    CHECK(err(R"({"type": "wood", "period": [4, 4, 0]})").find("wood takes no period") != std::string::npos);
    CHECK(err(R"({"type": "checkerboard", "period": [2.5, 4, 0]})")
              .find("/nodes/n/period: each period is a whole number of lattice cells") != std::string::npos);
    CHECK(err(R"({"type": "dots", "period": [-4, 4, 0]})").find("each period is a whole number") != std::string::npos);
    CHECK(err(R"({"type": "windy", "period": [4, 4, 0]})").find("a multiple of 10 cells, got [4,4,0]") != std::string::npos);
}

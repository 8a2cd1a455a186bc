// Golden-image regression, as OpenImageIO's testsuite does it: bake every
// example graph (data/examples/*.json) and compare each output with its
// golden image (tests/golden/, re-baked only by tests/golden/update.sh after a
// deliberate change) using texbake's own diff at a small threshold. Both run
// through the executable's entry point in-process: the same render and diff
// a user runs, without ~40 process starts.

#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <vector>

#include "helpers.h"

namespace fs = std::filesystem;

TEST_CASE("golden images: every example's every output matches tests/golden within one 8-bit step") {
    const fs::path golden = testing::sourcePath("tests/golden");
    const fs::path work = testing::scratchDir("golden");
    std::vector<fs::path> graphs;
    for (auto& e : fs::directory_iterator(testing::sourcePath("data/examples")))
        if (e.path().extension() == ".json") graphs.push_back(e.path());
    std::sort(graphs.begin(), graphs.end());
    REQUIRE(graphs.size() >= 19);  // the examples the README shows
    size_t compared = 0;
    for (const fs::path& g : graphs) {
        const std::string name = g.stem().string();
        INFO("example: " << name);
        const fs::path out = work / name;
        // Without --quiet: a shipped example bakes without a warning (fbm_seeds
        // and windy_plane printed clipping warnings on a newcomer's first run).
        auto r = testing::runInProcess("render " + g.string() + " --outdir " + out.string());
        REQUIRE_MESSAGE(r.status == 0, r.err);
        CHECK_MESSAGE(r.err.empty(), r.err);
        std::vector<fs::path> files;
        for (auto& e : fs::directory_iterator(out)) files.push_back(e.path());
        std::sort(files.begin(), files.end());
        CHECK(!files.empty());
        for (const fs::path& f : files) {
            const fs::path want = golden / f.filename();
            INFO("output: " << f.filename().string());
            CHECK_MESSAGE(fs::exists(want), "no golden image (run tests/golden/update.sh)");
            if (!fs::exists(want)) continue;
            // One 8-bit step anywhere is a warning (exit 1); more than two
            // steps in over 0.1% of the pixels fails (exit 2).
            auto d = testing::runInProcess("diff " + want.string() + " " + f.string() +
                                           " --warn 0.0040 --fail 0.0080 --failpercent 0.1");
            CHECK_MESSAGE(d.status <= 1, d.out);
            ++compared;
        }
    }
    MESSAGE(compared << " outputs of " << graphs.size() << " examples compared with their golden images");
}

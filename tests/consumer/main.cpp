// Bakes a graph through texbake's public API and checks two pixels against
// values worked out by hand: a 4×2 bake of the `uv` texture has
// u = (i + ½)/4 and v = 1 − (j + ½)/2 at pixel (i, j) (the bake grid of
// docs/format.md), so pixel (1, 0) holds (0.375, 0.75, 0) and pixel (3, 1)
// (0.875, 0.25, 0). probeUV at that pixel's centre must give the same value
// (it is the same evaluation), and the registry lists the built-in types
// with their parameters. It includes every installed header, so a public
// header that needs one of texbake's internal ones fails to compile here.

#include <cmath>
#include <cstdio>

#include "texbake/bake.h"
#include "texbake/compare.h"
#include "texbake/error.h"
#include "texbake/graph.h"
#include "texbake/pbrt.h"
#include "texbake/probe.h"
#include "texbake/registry.h"
#include "texbake/scene.h"
#include "texbake/vecmath.h"
#include "texbake/version.h"

int main() {
    const char* text = R"({"version": 1, "resolution": [4, 2], "nodes": {"uv": {"type": "uv"}},
                           "outputs": [{"node": "uv", "file": "uv.exr", "dtype": "float"}]})";
    try {
        texbake::Graph g = texbake::Graph::parse(text, "consumer.json", ".");
        auto cg = texbake::compile(g, {});
        std::vector<texbake::BakedImage> images = texbake::bake(*cg, {});
        const texbake::BakedImage& img = images.at(0);
        auto at = [&](int x, int y, int c) { return img.valueAsFloat((size_t(y) * img.width + x) * img.channels + c); };
        const texbake::ProbeSample probe = texbake::probeUV(*cg, 0.375, 0.75);
        const texbake::NodeType* checker = texbake::builtinRegistry().texture("checkerboard");
        const texbake::ParamSpec* aamode = checker ? checker->param("aamode") : nullptr;
        const bool listed = texbake::builtinRegistry().texture("uv") && texbake::builtinRegistry().texture("image") && aamode &&
                            aamode->kind == texbake::ParamKind::Enum && aamode->choices.size() == 3;
        std::printf("probe at uv (0.375, 0.75): (%g, %g, %g); the registry has %zu texture types, checkerboard's "
                    "aamode has %zu choices\n",
                    probe.value[0], probe.value[1], probe.value[2], texbake::builtinRegistry().textures().size(),
                    aamode ? aamode->choices.size() : size_t(0));
        const bool ok = listed && probe.channels == 3 && probe.value[0] == 0.375f && probe.value[1] == 0.75f &&
                        img.width == 4 && img.height == 2 && img.channels == 3 && at(1, 0, 0) == 0.375f &&
                        at(1, 0, 1) == 0.75f && at(1, 0, 2) == 0.0f && at(3, 1, 0) == 0.875f && at(3, 1, 1) == 0.25f;
        std::printf("texbake %s as a library: %dx%d, pixel (1,0) = (%g, %g, %g): %s\n", texbake::version(), img.width,
                    img.height, at(1, 0, 0), at(1, 0, 1), at(1, 0, 2), ok ? "as expected" : "WRONG");
        return ok ? 0 : 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "consumer: %s\n", e.what());
        return 1;
    }
}

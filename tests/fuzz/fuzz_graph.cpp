// libFuzzer target: arbitrary bytes through parsing, validation and a tiny
// render. Any crash, hang, leak or sanitizer report is a bug, and so is a
// value that is not finite (every output is baked as float and checked: a
// NaN or infinity on user input is a bug, docs/format.md's numerical
// behaviour); a graph error (texbake::Error) is the expected outcome for
// most inputs. scripts/fuzz.sh runs it with tests/fuzz/graph.dict, numbers
// at float's and double's edges.
//
//   cmake -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DTEXBAKE_FUZZ=ON && ninja -C build-fuzz texbake_fuzz_graph
//   ./build-fuzz/tests/fuzz/texbake_fuzz_graph -max_total_time=60 corpus/ tests/fuzz/seeds data/examples

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "texbake/bake.h"
#include "texbake/error.h"
#include "texbake/graph.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size > 1 << 16) return 0;
    try {
        // Image file names resolve against the examples, so seeds that use
        // images exercise the image path too.
        texbake::Graph g = texbake::Graph::parse(std::string(reinterpret_cast<const char*>(data), size), "fuzz",
                                                 TEXBAKE_EXAMPLES_DIR);
        auto cg = texbake::compile(g);
        // A tiny render: whatever the graph asks for, 8x6 pixels.
        cg->scene.width = 8;
        cg->scene.height = 6;
        for (auto& o : cg->outputs) {
            o.dtype = texbake::DType::Float;
            o.srgb = false;
        }
        texbake::BakeOptions bo;
        bo.threads = 1;
        auto images = texbake::bake(*cg, bo);
        for (const auto& img : images)
            for (size_t i = 0; i < img.bytes.size() / 4; ++i)
                if (!std::isfinite(img.valueAsFloat(i))) {
                    std::fprintf(stderr, "texbake_fuzz_graph: a non-finite value (%g) at value %zu of an output\n",
                                 double(img.valueAsFloat(i)), i);
                    std::abort();
                }
    } catch (const texbake::Error&) {
    }
    return 0;
}

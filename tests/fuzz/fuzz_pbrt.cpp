// libFuzzer target: arbitrary bytes as a pbrt scene through import-pbrt's
// reader, the graph it writes through compile, and a tiny bake. A
// texbake::Error is the expected outcome for most inputs; a crash, hang,
// leak or sanitizer report is a bug. Include files and images resolve
// against data/pbrt, so the seeds (data/pbrt's scene) reach images too.

#include <cstdint>
#include <string>

#include "texbake/bake.h"
#include "texbake/error.h"
#include "texbake/graph.h"
#include "texbake/pbrt.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size > 1 << 16) return 0;
    try {
        const std::filesystem::path name = std::filesystem::path(TEXBAKE_PBRT_DIR) / "fuzz.pbrt";
        texbake::PbrtImportOptions o;
        o.width = 8;
        o.height = 6;
        texbake::PbrtImport imp =
            texbake::importPbrtText(std::string(reinterpret_cast<const char*>(data), size), name, o);
        texbake::Graph g = texbake::Graph::parse(imp.graph.dump(), "fuzz.json", TEXBAKE_PBRT_DIR);
        auto cg = texbake::compile(g);
        texbake::BakeOptions bo;
        bo.threads = 1;
        auto images = texbake::bake(*cg, bo);
        (void)images;
    } catch (const texbake::Error&) {
    }
    return 0;
}

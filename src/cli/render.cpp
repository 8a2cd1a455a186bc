// texbake render: bakes a graph's outputs (or one node) to image files.

#include <chrono>
#include <cstdio>

#include <OpenImageIO/hash.h>

#include "cli/cli.h"
#include "texbake/bake.h"
#include "texbake/error.h"
#include "texbake/version.h"

namespace texbake::cli {

namespace {

struct RenderArgs {
    std::string graph, output, node, res, outdir, region, tile;
    std::vector<std::string> sets;
    int threads = 0, spp = 64;
    bool reference = false, stats = false;
};

void parseRegion(const std::string& text, BakeOptions& o) {
    char extra;
    if (std::sscanf(text.c_str(), "%d,%d,%d,%d%c", &o.x0, &o.y0, &o.x1, &o.y1, &extra) != 4)
        throw Error("--region " + text, "expected X0,Y0,X1,Y1 (pixels, X1 and Y1 exclusive)");
}

/// What every written file carries, so a CI failure can be traced to its
/// inputs: texbake's version, the graph and its content hash, the overrides,
/// and for region renders the window and the full size (`texbake stitch`).
Metadata provenance(const Graph& g, const CompiledGraph& cg, const BakeOptions& bo) {
    Metadata md = {{"Software", std::string("texbake ") + version()},
                   {"texbake:version", version()},
                   {"texbake:graph", g.name()},
                   {"texbake:graph_sha1", OIIO::SHA1::digest(g.text().data(), g.text().size())},
                   {"texbake:overrides", nlohmann::json(g.overrides()).dump()},
                   {"texbake:full_size", std::to_string(cg.scene.width) + "x" + std::to_string(cg.scene.height)}};
    if (bo.reference) md.push_back({"texbake:reference_spp", std::to_string(bo.spp)});
    if (bo.x1 > 0) {
        md.push_back({"texbake:region", std::to_string(bo.x0) + "," + std::to_string(bo.y0) + "," +
                                            std::to_string(bo.x1) + "," + std::to_string(bo.y1)});
    }
    return md;
}

std::vector<Metadata> perOutput(const CompiledGraph& cg) {
    std::vector<Metadata> v;
    for (auto& o : cg.outputs) v.push_back({{"texbake:node", o.node}});
    return v;
}

/// --node without -o: the graph's own file for that node, else NODE.png.
std::string defaultFileFor(const Graph& g, const std::string& node) {
    auto outs = g.doc().find("outputs");
    if (outs != g.doc().end() && outs->is_array())
        for (auto& o : *outs)
            if (o.is_object() && o.value("node", "") == node && o.contains("file") && o["file"].is_string())
                return o["file"].get<std::string>();
    return node + ".png";
}

/// --tile K/N: band K (0-based) of N horizontal bands of the full image.
void parseTile(const std::string& text, int height, int width, BakeOptions& o) {
    int k = -1, n = 0;
    char extra;
    if (std::sscanf(text.c_str(), "%d/%d%c", &k, &n, &extra) != 2 || n < 1 || k < 0 || k >= n || n > height)
        throw Error("--tile " + text, "expected K/N with 0 <= K < N <= the image height");
    o.x0 = 0;
    o.x1 = width;
    o.y0 = int(int64_t(height) * k / n);
    o.y1 = int(int64_t(height) * (k + 1) / n);
}

int run(const RenderArgs& a) {
    using Clock = std::chrono::steady_clock;
    auto t0 = Clock::now();
    Graph g = loadWithOverrides(a.graph, a.sets);
    CompileOptions co;
    co.reference = a.reference;
    co.onlyNode = a.node;
    co.onlyFile = a.output;
    const bool fileFromCommandLine = !a.output.empty();
    if (!a.node.empty() && a.output.empty()) co.onlyFile = defaultFileFor(g, a.node);
    auto cg = compile(g, co);
    if (!a.res.empty()) parseResolution(a.res, cg->scene.width, cg->scene.height);
    BakeOptions bo;
    bo.threads = a.threads;
    bo.reference = a.reference;
    bo.spp = a.spp;
    if (!a.region.empty()) parseRegion(a.region, bo);
    if (!a.tile.empty()) {
        if (!a.region.empty()) throw Error("--tile", "give --region or --tile, not both");
        parseTile(a.tile, cg->scene.height, cg->scene.width, bo);
    }

    std::vector<std::filesystem::path> paths;
    for (auto& o : cg->outputs) paths.push_back(outputPath(g, o.file, a.outdir, fileFromCommandLine));
    auto t1 = Clock::now();
    BakeStats stats;
    std::vector<BakedImage> images = bake(*cg, bo, &stats);
    auto t2 = Clock::now();
    writeImagesAtomic(paths, images, provenance(g, *cg, bo), perOutput(*cg));
    auto t3 = Clock::now();
    if (a.stats) {
        auto s = [](Clock::time_point x, Clock::time_point y) { return std::chrono::duration<double>(y - x).count(); };
        std::printf("isa       %s\n", isaName());
        std::printf("load      %9.3f s\n", s(t0, t1));
        std::printf("evaluate  %9.3f s  (%d threads, %llu samples, %.3g samples/s, %.2f ns/sample/thread)\n",
                    stats.evalSeconds, stats.threads, (unsigned long long)stats.samples,
                    stats.samples / std::max(stats.evalSeconds, 1e-9),
                    stats.evalSeconds * stats.threads * 1e9 / std::max<double>(1, stats.samples));
        std::printf("  encode  %9.3f s  (thread-seconds converting to the output dtype, inside evaluate)\n",
                    stats.encodeSeconds);
        std::printf("write     %9.3f s\n", s(t2, t3));
        for (auto& p : paths) std::printf("wrote     %s\n", p.string().c_str());
    }
    return 0;
}

}  // namespace

void addRender(CLI::App& app, int& status) {
    auto a = std::make_shared<RenderArgs>();
    CLI::App* c = app.add_subcommand("render", "bake the graph's outputs to image files");
    c->add_option("graph", a->graph, "graph file (JSON)")->required();
    c->add_option("-o,--output", a->output, "output file (relative to the current folder)");
    c->add_option("--node", a->node, "bake only this node");
    c->add_option("--res", a->res, "resolution WxH, overriding the graph's");
    c->add_option("--set", a->sets, "override a parameter: NODE.PARAM=JSON (repeatable)");
    c->add_option("--outdir", a->outdir, "folder for the graph's output files");
    c->add_option("--threads", a->threads, "threads (default: all cores)")->check(CLI::Range(0, 1024));
    c->add_flag("--reference", a->reference, "bake the ground truth: mean of --spp point samples, no antialiasing");
    c->add_option("--spp", a->spp, "samples per pixel for --reference (default 64)")->check(CLI::Range(1, 65536));
    c->add_option("--region", a->region, "bake only the window X0,Y0,X1,Y1 of the full image (X1, Y1 exclusive)");
    c->add_option("--tile", a->tile, "bake only band K of N horizontal bands (K/N, K from 0), for render farms");
    c->add_flag("--stats", a->stats, "print where the time went");
    c->callback([a, &status] { status = run(*a); });
}

}  // namespace texbake::cli

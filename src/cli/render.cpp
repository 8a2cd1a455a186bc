// texbake render: bakes a graph's outputs (or one node) to image files.

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>

#include "cli/cli.h"
#include "cli/render.h"
#include "cli/render_report.h"
#include "core/atomic_files.h"
#include "texbake/bake.h"
#include "texbake/error.h"
#include "core/isa.h"
#include "core/limits.h"
#include "texbake/version.h"
#include "io/formats.h"
#include "io/sha1.h"

namespace texbake::cli {

namespace {


void parseRegion(const std::string& text, BakeOptions& o) {
    PixelRect r;
    std::string why;
    if (!parseRect(text, r, why)) throw Error("--region " + text, why);
    o.x0 = r.x0;
    o.y0 = r.y0;
    o.x1 = r.x1;
    o.y1 = r.y1;
}

/// What every written file carries, so a CI failure can be traced to its
/// inputs: texbake's version, the graph and its content hash, the overrides,
/// and for region renders the window and the full size (`texbake stitch`).
Metadata provenance(const Graph& g, const CompiledGraph& cg, const BakeOptions& bo) {
    Metadata md = {{"Software", std::string("texbake ") + version()},
                   {"texbake:version", version()},
                   {"texbake:graph", g.name()},
                   {"texbake:graph_sha1", io::sha1Hex(g.text().data(), g.text().size())},
                   {"texbake:overrides", nlohmann::json(g.overrides()).dump()},
                   {"texbake:full_size", formatSize({cg.scene.width, cg.scene.height})}};
    if (bo.reference) md.push_back({"texbake:reference_spp", std::to_string(bo.spp)});
    if (bo.x1 > 0) {
        md.push_back({"texbake:region", formatRect({bo.x0, bo.y0, bo.x1, bo.y1})});
    }
    return md;
}

std::vector<Metadata> perOutput(const CompiledGraph& cg) {
    std::vector<Metadata> v;
    for (auto& o : cg.outputs)
        v.push_back({{o.kind == OutputSpec::Kind::Node ? "texbake:node" : "texbake:channels", o.sourceLabel()}});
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
    Part p;
    std::string why;
    if (!parsePart(text, p, why) || p.n > height)
        throw Error("--tile " + text, "expected K/N with 0 <= K < N <= the image height");
    o.x0 = 0;
    o.x1 = width;
    o.y0 = int(int64_t(height) * p.k / p.n);
    o.y1 = int(int64_t(height) * (p.k + 1) / p.n);
}

}  // namespace

/// Bakes one compiled graph and writes its outputs to `paths`.
void bakeAndWrite(const RenderArgs& a, const Graph& g, const CompiledGraph& cg, const BakeOptions& base,
                  const std::vector<std::filesystem::path>& paths, Clock::time_point t0, size_t variant) {
    auto t1 = Clock::now();
    BakeStats stats;
    bool show = !a.quiet && (a.progress || ::isatty(2));
    ProgressBar bar(show);
    BakeOptions bo = base;
    bo.onTile = [&bar, &a](size_t done, size_t total) {
        bar.update(done, total);
        if (a.onTile) a.onTile(done, total);
    };
    std::vector<BakedImage> images = bake(cg, bo, &stats);
    std::vector<WriteOptions> writes;
    for (const OutputSpec& o : cg.outputs) {
        writes.push_back(o.write);
        if (a.compression >= 0) writes.back().compression = a.compression;  // render --compression over the output's
    }
    auto t2 = Clock::now();
    writeImagesAtomic(paths, images, writes, provenance(g, cg, bo), perOutput(cg));
    auto t3 = Clock::now();
    if (!a.quiet) warnClipped(stats, images, paths);
    if (!a.stats) return;
    StatsReport report;
    report.graph = g.name();
    report.json = a.json;
    if (!a.variants.empty()) report.variant = int(variant);
    report.loadSeconds = secondsBetween(t0, t1);
    report.writeSeconds = secondsBetween(t2, t3);
    printStats(report, stats, images, paths);
}

/// A graph's outputs stay under its folder (or --outdir): graphs from pull
/// requests must not write elsewhere. No output may replace an input image.
void checkOutputs(const RenderArgs& a, const Graph& g, const CompiledGraph& cg,
                  const std::vector<std::filesystem::path>& paths, bool fromCommandLine) {
    namespace fs = std::filesystem;
    std::error_code ec;
    for (size_t i = 0; i < paths.size(); ++i) {
        const std::string where = fromCommandLine ? "-o" : g.name() + ": " + cg.outputs[i].pointer + "/file";
        if (!fromCommandLine && !a.allowAnyPath) {
            // Lexically, from absolute forms: an absolute path inside the folder is fine.
            fs::path folder = a.outdir.empty() ? g.dir() : fs::path(a.outdir);
            if (folder.empty()) folder = ".";  // a graph in the current folder
            fs::path base = fs::absolute(folder, ec).lexically_normal();
            fs::path full = fs::absolute(paths[i], ec).lexically_normal();
            auto rel = full.lexically_relative(base);
            bool escapes = rel.empty() || *rel.begin() == "..";
            if (escapes)
                throw Error(where, "\"" + cg.outputs[i].file + "\" is outside " +
                                       (a.outdir.empty() ? "the graph's folder" : "--outdir") +
                                       " (use --allow-any-path to allow it)");
        }
        for (const std::string& input : cg.inputFiles)
            if (fs::weakly_canonical(paths[i], ec) == fs::weakly_canonical(input, ec))
                throw Error(where, "would overwrite " + input + ", an image the graph reads");
    }
}

/// Each file's format takes an image of the size it will get (PNG at most
/// 10⁶ pixels a side, JPEG 65500), said before the bake.
void checkFormatSizes(const Graph& g, const CompiledGraph& cg, const BakeOptions& bo,
                      const std::vector<std::filesystem::path>& paths, bool fromCommandLine) {
    const int w = bo.x1 > bo.x0 ? bo.x1 - bo.x0 : cg.scene.width, h = bo.y1 > bo.y0 ? bo.y1 - bo.y0 : cg.scene.height;
    for (size_t i = 0; i < paths.size(); ++i) {
        const std::string problem = io::sizeProblem(paths[i], w, h);
        if (!problem.empty())
            throw Error(fromCommandLine ? "-o " + paths[i].string() : g.name() + ": " + cg.outputs[i].pointer + "/file",
                        problem);
    }
}

/// Refuses bakes whose images would not fit before anything is allocated.
void checkSize(const RenderArgs& a, const CompiledGraph& cg) {
    const double pixels = double(cg.scene.width) * cg.scene.height;
    double bytes = 0;
    for (auto& o : cg.outputs)
        bytes += pixels * o.channels * double(io::dtypeBytes(o.dtype));
    if (pixels > double(a.maxPixels) || pixels >= 4294967296.0)
        throw Error("resolution " + std::to_string(cg.scene.width) + "x" + std::to_string(cg.scene.height),
                    std::to_string((long long)pixels) + " pixels is over the limit of " + std::to_string(a.maxPixels) +
                        " (--max-pixels; the outputs would take " + std::to_string(int(bytes / (1 << 20))) + " MiB)");
}

BakeOptions bakeOptions(const RenderArgs& a, const CompiledGraph& cg) {
    BakeOptions bo;
    bo.threads = a.threads;
    bo.reference = a.reference;
    bo.spp = a.spp;
    if (!a.region.empty()) parseRegion(a.region, bo);
    if (!a.tile.empty()) {
        if (!a.region.empty()) throw Error("--tile", "give --region or --tile, not both");
        parseTile(a.tile, cg.scene.height, cg.scene.width, bo);
    }
    return bo;
}

namespace {

CompileOptions compileOptions(const RenderArgs& a, const Graph& g) {
    CompileOptions co;
    co.reference = a.reference;
    co.onlyNode = a.node;
    co.onlyFile = a.output;
    co.dtype = a.dtype;
    co.encoding = a.encoding;
    co.format = a.format;
    co.limits = a.limits;
    if (!a.node.empty() && a.output.empty()) co.onlyFile = defaultFileFor(g, a.node);
    return co;
}

/// One graph, compiled and checked, with the files it will write: nothing
/// is baked or written yet.
struct PlannedGraph {
    Graph g;
    std::unique_ptr<CompiledGraph> cg;
    BakeOptions bo;
    std::vector<std::filesystem::path> paths;
    Clock::time_point t0;
};

std::unique_ptr<PlannedGraph> planGraph(const RenderArgs& a, Graph graph, Clock::time_point t0) {
    auto p = std::make_unique<PlannedGraph>(PlannedGraph{std::move(graph), nullptr, {}, {}, t0});
    const Graph& g = p->g;
    p->cg = compile(g, compileOptions(a, g));
    CompiledGraph& cg = *p->cg;
    if (!a.res.empty()) std::tie(cg.scene.width, cg.scene.height) = sizeOf(a.res).pair();
    p->bo = bakeOptions(a, cg);
    const bool fileFromCommandLine = !a.output.empty();
    if (!fileFromCommandLine && !a.name.empty()) {
        // --name "{graph}_{output}.{ext}" and --format EXT for a plain render (sbsrender's
        // --output-name, maketx's --format); the outputs' own names where --name is absent.
        p->paths = nameOutputs(a, g, compileOptions(a, g), cg, a.name, 0, 0, nlohmann::json::object(), "--name",
                               std::vector<bool>(cg.outputs.size(), false));
    } else {
        for (auto& o : cg.outputs) p->paths.push_back(outputPath(g, o.file, a.outdir, fileFromCommandLine));
    }
    checkOutputs(a, g, cg, p->paths, fileFromCommandLine);
    // Two outputs to one file: the second would silently replace the first.
    FileClaims claims;
    for (size_t i = 0; i < p->paths.size(); ++i)
        if (const std::string* first = claims.claim(p->paths[i], cg.outputs[i].pointer))
            throw Error(g.name() + ": " + cg.outputs[i].pointer + "/file",
                        "\"" + cg.outputs[i].file + "\" is also written by " + *first);
    checkSize(a, cg);
    checkFormatSizes(g, cg, p->bo, p->paths, fileFromCommandLine);
    checkWritable(p->paths);  // an unwritable folder fails now, not after the bake
    return p;
}

/// One graph: its outputs, or its --variants.
int run(const RenderArgs& a) {
    auto t0 = Clock::now();
    Graph g = loadWithOverrides(a.graph, a.sets, a.limits);
    if (!a.variants.empty()) {
        if (!a.output.empty()) throw Error("--variants", "name the variants' files with --name, not -o");
        return runVariants(a, g, compileOptions(a, g), nullptr);
    }
    auto p = planGraph(a, std::move(g), t0);
    bakeAndWrite(a, p->g, *p->cg, p->bo, p->paths, p->t0, 0);
    return 0;
}

/// Several graphs in one process (one start-up for a whole batch): each
/// graph's errors are reported and the others still bake; exit 1 if any
/// failed. As for variants, every graph is compiled and its files named
/// first, and two graphs writing one file stop the run before anything is
/// written.
int runMany(RenderArgs a) {
    if (!a.output.empty()) throw Error("-o", "names one file; with several graphs, use --outdir");
    if (!a.variants.empty()) throw Error("--variants", "applies to one graph; run one render per graph");
    std::vector<std::unique_ptr<PlannedGraph>> plans;
    size_t failed = 0;
    const auto [shardK, shardN] = shardOf(a);
    for (size_t i = 0; i < a.graphs.size(); ++i) {
        if (i % shardN != shardK) continue;  // another shard's graph (--shard K/N)
        const std::string& file = a.graphs[i];
        a.graph = file;
        try {
            auto t0 = Clock::now();
            plans.push_back(planGraph(a, loadWithOverrides(file, a.sets, a.limits), t0));
        } catch (const Error& e) {
            std::fprintf(stderr, "texbake: error: %s\n", flagged(e).c_str());
            ++failed;
        }
    }
    FileClaims claims;
    size_t clashes = 0;
    for (auto& p : plans)
        for (size_t i = 0; i < p->paths.size(); ++i)
            if (const std::string* first = claims.claim(p->paths[i], p->g.name())) {
                std::fprintf(stderr, "texbake: error: %s\n",
                             flagged(Error(p->g.name() + ": " + p->cg->outputs[i].pointer + "/file",
                                           "writes " + p->paths[i].string() + ", as " + *first +
                                               " does (use --outdir per graph)"))
                                 .c_str());
                ++clashes;
            }
    if (clashes) {
        if (!a.quiet) std::fprintf(stderr, "0 graphs baked: %s named twice\n", counted(clashes, "file").c_str());
        return 1;
    }
    size_t done = 0;
    for (auto& p : plans) {
        try {
            bakeAndWrite(a, p->g, *p->cg, p->bo, p->paths, p->t0, 0);
            ++done;
        } catch (const Error& e) {
            std::fprintf(stderr, "texbake: error: %s\n", flagged(e).c_str());
            ++failed;
        }
        p.reset();  // the compiled graph is not needed any more
    }
    if (!a.quiet) std::fprintf(stderr, "%s baked, %zu failed\n", counted(done, "graph").c_str(), failed);
    return failed ? 1 : 0;
}

}  // namespace

namespace {

RenderArgs argsOf(const Graph& g, const RenderRequest& r) {
    RenderArgs a;
    a.graph = g.name();
    a.graphs = {a.graph};
    a.outdir = r.outdir;
    a.node = r.node;
    a.output = r.output;
    a.res = r.res;
    a.region = r.region;
    a.dtype = r.dtype;
    a.encoding = r.encoding;
    a.format = r.format;
    a.threads = r.threads;
    a.spp = r.spp;
    a.reference = r.reference;
    a.maxPixels = r.maxPixels;
    a.limits = r.limits;
    a.onTile = r.onTile;
    a.quiet = true;
    return a;
}

}  // namespace

std::vector<std::filesystem::path> renderFiles(const Graph& g, const RenderRequest& r) {
    const RenderArgs a = argsOf(g, r);
    auto p = planGraph(a, g, Clock::now());
    bakeAndWrite(a, p->g, *p->cg, p->bo, p->paths, p->t0, 0);
    return p->paths;
}

std::vector<FloatOutput> bakeFloat(const Graph& g, const RenderRequest& r, BakeStats* stats) {
    RenderArgs a = argsOf(g, r);
    a.format = "exr";
    a.dtype = "float";
    a.encoding = "linear";
    CompileOptions co = compileOptions(a, g);
    std::vector<std::string> keys;
    if (!a.node.empty()) {
        keys.push_back(a.output.empty() ? co.onlyFile : a.output);
        co.onlyFile = std::filesystem::path(keys.back()).replace_extension(".exr").string();
        co.format.clear();
    }
    auto cg = compile(g, co);
    if (a.node.empty())
        for (auto& o : g.doc()["outputs"]) keys.push_back(o["file"].get<std::string>());  // compile checked them
    if (!a.res.empty()) std::tie(cg->scene.width, cg->scene.height) = sizeOf(a.res).pair();
    checkSize(a, *cg);
    BakeOptions bo = bakeOptions(a, *cg);
    bo.onTile = a.onTile;
    std::vector<BakedImage> images = bake(*cg, bo, stats);
    std::vector<FloatOutput> out;
    for (size_t i = 0; i < images.size(); ++i) out.push_back({keys[i], std::move(images[i])});
    return out;
}

std::unique_ptr<CompiledGraph> checkRender(const Graph& g, const Limits& limits) {
    RenderArgs a;
    a.limits = limits;
    a.graph = g.name();
    a.graphs = {a.graph};
    return std::move(planGraph(a, g, Clock::now())->cg);
}

int bakeVariants(const std::string& graph, const std::string& variants, const std::string& outdir,
                 const std::string& res, std::vector<BakedVariant>& produced) {
    RenderArgs a;
    a.graph = graph;
    a.graphs = {graph};
    a.variants = variants;
    a.outdir = outdir;
    a.res = res;
    a.quiet = true;
    Graph g = loadWithOverrides(graph, {}, Limits{});
    return runVariants(a, g, CompileOptions{}, &produced);
}

void addRender(CLI::App& app, int& status) {
    auto a = std::make_shared<RenderArgs>();
    CLI::App* c = app.add_subcommand("render", "bake the graph's outputs to image files");
    c->add_option("graphs", a->graphs, "graph files (JSON); several bake in one process, - reads standard input")
        ->required();
    c->add_option("-o,--output", a->output, "output file (relative to the current folder)");
    c->add_option("--node", a->node, "bake only this node");
    c->add_option("--res", a->res, "resolution WxH, overriding the graph's")->check(resolutionCheck());
    addSetOption(c, a->sets);
    c->add_option("--outdir", a->outdir, "folder for the graph's output files");
    c->add_option("--dtype", a->dtype, "sample type of every output of this run: uint8, uint16, half or float");
    c->add_option("--encoding", a->encoding, "encoding of every output of this run: srgb or linear");
    c->add_option("--threads", a->threads, "threads (default: all cores)")->check(CLI::Range(0, 1024));
    c->add_option("--compression", a->compression,
                  "PNG zlib level for every PNG written: 0 fastest ... 9 smallest (default: the output's, else 3)")
        ->check(CLI::Range(0, 9));
    auto ref = c->add_flag("--reference", a->reference, "bake the ground truth: mean of --spp point samples, no antialiasing");
    // Options that would do nothing alone are errors, not silently ignored.
    c->add_option("--spp", a->spp, "samples per pixel for --reference (default 64)")->check(CLI::Range(1, 65536))->needs(ref);
    auto region = c->add_option("--region", a->region, "bake only the window X0,Y0,X1,Y1 of the full image (X1, Y1 exclusive)")->check(regionCheck());
    c->add_option("--tile", a->tile, "bake only band K of N horizontal bands (K/N, K from 0), for render farms")
        ->check(tileCheck())
        ->excludes(region);  // both at once: a malformed command line (exit 2)
    c->add_option("--shard", a->shard,
                  "bake only shard K of N (K from 0) of a --variants batch or of several graphs: line (graph) i goes to "
                  "shard i mod N, for job arrays")
        ->check(tileCheck());
    auto stats = c->add_flag("--stats", a->stats, "print where the time went and the peak memory");
    c->add_flag("--json", a->json, "with --stats: one JSON object per bake on stdout")->needs(stats);
    auto variants = c->add_option("--variants", a->variants, "JSON Lines: one object of NODE.PARAM overrides per line (and an optional \"name\")");
    auto name = c->add_option("--name", a->name, "output file names, e.g. \"{graph}_{output}.{ext}\" or for variants \"{graph}_{index}.png\" ({graph} {index} {line} {output} {node} {ext} {name} or any variant key; an output's folder is kept)");
    auto format = c->add_option("--format", a->format, "write every output in this format: png, jpg, tif, exr, hdr or tx (the extension replaced)")
        ->check(CLI::Validator([](std::string& f) -> std::string {
            return io::formatForPath("x." + f) ? "" : f + " is not a format texbake writes (" + io::extensionList() + ")";
        }, "EXT"));
    auto out = c->get_option("-o");
    name->excludes(out);
    format->excludes(out);
    (void)variants;
    addLimitOption(c, a->limitArgs);
    c->add_flag("--allow-any-path", a->allowAnyPath, "let the graph's outputs leave its folder (absolute paths, ..)");
    c->add_option("--max-pixels", a->maxPixels, "refuse larger images (default 268435456 = 16384²; at most 2³²−1)")
        ->check(CLI::Range(1LL, 4294967295LL));
    auto q = c->add_flag("-q,--quiet", a->quiet, "print only errors: no progress bar, no clipping warnings, no batch summary");
    c->add_flag("--progress", a->progress, "a progress bar even when stderr is not a terminal")->excludes(q);
    c->callback([a, &status] {
        a->limits = limitsFrom(a->limitArgs);
        checkStdinOnce(a->graphs);
        if (a->graphs.size() == 1 && (a->shard.empty() || !a->variants.empty())) {  // --shard of graphs: runMany
            a->graph = a->graphs[0];
            status = run(*a);
        } else {
            status = runMany(*a);
        }
    });
}

}  // namespace texbake::cli

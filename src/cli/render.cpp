// texbake render: bakes a graph's outputs (or one node) to image files.

#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>

#include "cli/cli.h"
#include "bake/write.h"
#include "texbake/bake.h"
#include "texbake/error.h"
#include "core/isa.h"
#include "core/limits.h"
#include "texbake/version.h"
#include "io/formats.h"
#include "io/sha1.h"

namespace texbake::cli {

namespace {

/// Each per-ISA family's build, for --stats --json.
nlohmann::ordered_json isaFamiliesJson() {
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    for (const auto& [family, build] : isa::familyBuilds()) j[family] = build;
    return j;
}

struct RenderArgs {
    std::vector<std::string> graphs;  ///< as given; `graph` is the one being baked
    std::string graph, output, node, res, outdir, region, tile, shard, variants, name, format, dtype, encoding;
    std::vector<std::string> sets, limits;
    int threads = 0, spp = 64, compression = -1;
    bool reference = false, stats = false, json = false, quiet = false, progress = false, allowAnyPath = false;
    long long maxPixels = 1LL << 28;
    std::function<void(size_t, size_t)> onTile;  ///< a caller's, after the progress bar's
};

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

using Clock = std::chrono::steady_clock;
double secondsBetween(Clock::time_point x, Clock::time_point y) { return std::chrono::duration<double>(y - x).count(); }

double peakMemoryMB() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_maxrss / 1024.0;  // Linux reports kilobytes
}

/// Draws "[=====     ]  45%  2.3 s left" on stderr, at most every 0.1 s, once
/// the bake has run for a second; any thread may call it.
class ProgressBar {
  public:
    explicit ProgressBar(bool enabled) : enabled_(enabled), start_(Clock::now()) {}
    ~ProgressBar() {
        if (drawn_) std::fprintf(stderr, "\r%60s\r", "");
    }
    void update(size_t done, size_t total) {
        if (!enabled_ || !mutex_.try_lock()) return;
        auto now = Clock::now();
        double elapsed = secondsBetween(start_, now);
        if (elapsed > 1.0 && secondsBetween(last_, now) > 0.1 && total > 0) {
            double f = double(done) / double(total);
            int bars = int(f * 30);
            double left = f > 0 ? elapsed * (1 - f) / f : 0;
            std::fprintf(stderr, "\r[%.*s%*s] %3d%%  %.1f s left ", bars, "==============================", 30 - bars,
                         "", int(f * 100), left);
            std::fflush(stderr);
            last_ = now;
            drawn_ = true;
        }
        mutex_.unlock();
    }

  private:
    bool enabled_, drawn_ = false;
    Clock::time_point start_, last_;
    std::mutex mutex_;
};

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
    for (size_t i = 0; i < images.size(); ++i)
        if (a.compression >= 0) images[i].compression = a.compression;  // bake() gave each output its own
    auto t2 = Clock::now();
    writeImagesAtomic(paths, images, provenance(g, cg, bo), perOutput(cg));
    auto t3 = Clock::now();
    // Integer files hold [0, 1]: say what was clipped instead of losing it silently.
    auto clipped = [&](size_t i) {
        const ValueRange& r = stats.ranges[i];
        return r.below + r.above + r.nonFinite;
    };
    for (size_t i = 0; i < images.size() && !a.quiet; ++i) {
        if (!io::isInteger(images[i].dtype) || clipped(i) == 0) continue;
        const ValueRange& r = stats.ranges[i];
        std::fprintf(stderr,
                     "texbake: warning: %s: %.3g%% of the values were clipped to [0, 1] (they range from %.4g to %.4g%s); "
                     "map it into [0, 1] with a remap node (\"in\": [lo, hi]) or write a float format (.exr)\n",
                     paths[i].string().c_str(), 100.0 * double(clipped(i)) / double(std::max<uint64_t>(1, r.values)),
                     r.lo, r.hi, r.nonFinite ? ", and some are not finite" : "");
    }
    if (!a.stats) return;
    for (size_t i = 0; i < images.size(); ++i)  // outside the timed bake
        if (!io::isInteger(images[i].dtype)) stats.ranges[i] = rangeOf(images[i]);
    nlohmann::ordered_json ranges = nlohmann::ordered_json::array();
    for (size_t i = 0; i < images.size(); ++i) {
        const ValueRange& r = stats.ranges[i];
        ranges.push_back({{"file", paths[i].string()}, {"min", r.lo}, {"max", r.hi},
                          {"clipped_fraction", io::isInteger(images[i].dtype)
                                                   ? double(clipped(i)) / double(std::max<uint64_t>(1, r.values))
                                                   : 0.0}});
    }
    nlohmann::ordered_json nodesJson = nlohmann::ordered_json::object();
    for (const auto& [node, secs] : stats.nodeSeconds) nodesJson[node] = secs;
    if (a.json) {
        nlohmann::ordered_json j = {{"graph", g.name()},
                                    {"isa", isaName()},
                                    {"isa_families", isaFamiliesJson()},
                                    {"load_s", secondsBetween(t0, t1)},
                                    {"evaluate_s", stats.evalSeconds},
                                    {"encode_thread_s", stats.encodeSeconds},
                                    {"geometry_thread_s", stats.geometrySeconds},
                                    {"nodes_thread_s", nodesJson},
                                    {"write_s", secondsBetween(t2, t3)},
                                    {"threads", stats.threads},
                                    {"samples", stats.samples},
                                    {"samples_per_s", stats.samples / std::max(stats.evalSeconds, 1e-9)},
                                    {"peak_memory_mb", peakMemoryMB()}};
        if (!a.variants.empty()) j["variant"] = variant;
        std::vector<std::string> files;
        for (auto& p : paths) files.push_back(p.string());
        j["outputs"] = files;
        j["ranges"] = ranges;  // per output: the values before storing (linear), and what an integer file clipped
        nlohmann::ordered_json oct = nlohmann::ordered_json::object();
        for (const auto& o : stats.octaves)
            oct[o.node] = {{"asked", o.asked}, {"min", o.min}, {"mean", o.mean}, {"max", o.max}};
        j["octaves"] = oct;  // per noise node: octaves asked and evaluated after the footprint clamp
        std::printf("%s\n", j.dump().c_str());
        return;
    }
    std::printf("isa       %s\n", isaName());
    std::printf("load      %9.3f s\n", secondsBetween(t0, t1));
    std::printf("evaluate  %9.3f s  (%d threads, %llu samples, %.3g samples/s, %.2f ns/sample/thread)\n",
                stats.evalSeconds, stats.threads, (unsigned long long)stats.samples,
                stats.samples / std::max(stats.evalSeconds, 1e-9),
                stats.evalSeconds * stats.threads * 1e9 / std::max<double>(1, stats.samples));
    std::printf("  geometry %8.3f s  (thread-seconds: sample positions, rays, hits, differentials)\n",
                stats.geometrySeconds);
    for (const auto& [node, secs] : stats.nodeSeconds)
        std::printf("  node    %9.3f s  %s\n", secs, node.c_str());
    std::printf("  encode  %9.3f s  (thread-seconds converting to the output dtype, inside evaluate)\n",
                stats.encodeSeconds);
    for (const auto& o : stats.octaves)
        std::printf("  octaves %s: %d asked, %.3g evaluated on average (%.3g to %.3g; the footprint clamp)\n",
                    o.node.c_str(), o.asked, o.mean, o.min, o.max);
    std::printf("write     %9.3f s\n", secondsBetween(t2, t3));
    std::printf("memory    %9.1f MB peak\n", peakMemoryMB());
    for (size_t i = 0; i < paths.size(); ++i)
        std::printf("wrote     %s  (values %.4g … %.4g)\n", paths[i].string().c_str(), stats.ranges[i].lo,
                    stats.ranges[i].hi);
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

std::string expandName(const std::string& tmpl, const Graph& g, const OutputSpec& o, size_t index, size_t line,
                       const nlohmann::json& variant, const std::string& where);


/// The files the outputs are written to when --name, --format or a variant
/// names them: TEMPLATE expanded per output (its folder part kept: {output}
/// of "maps/a.png" under "{output}_x.{ext}" is maps/a_x.png), or the
/// output's own file where `keep[i]`; --format replaces the extension. A new
/// extension picks the format, as for any output (its dtype and encoding
/// re-chosen); packed and layered outputs keep theirs.
std::vector<std::filesystem::path> nameOutputs(const RenderArgs& a, const Graph& g, const CompileOptions& co,
                                               CompiledGraph& cg, const std::string& tmpl, size_t index, size_t line,
                                               const nlohmann::json& v, const std::string& where,
                                               const std::vector<bool>& keep) {
    std::vector<std::filesystem::path> paths;
    for (size_t i = 0; i < cg.outputs.size(); ++i) {
        OutputSpec& o = cg.outputs[i];
        std::filesystem::path file = keep[i] ? std::filesystem::path(o.file) : std::filesystem::path(expandName(tmpl, g, o, index, line, v, where));
        if (!keep[i] && file.parent_path().empty()) file = std::filesystem::path(o.file).parent_path() / file;
        if (!io::formatForPath(file))
            throw Error(where, "names " + file.string() + ", whose format texbake does not write (use " +
                                   io::extensionList() + ")");
        if (io::lowerExtension(file) != io::lowerExtension(o.file)) {
            if (o.kind != OutputSpec::Kind::Node)
                throw Error(where, file.string() + " has another extension than " + o.file +
                                       "; a packed or layered output keeps its format");
            CompileOptions one = co;
            one.onlyNode = o.node;
            one.onlyFile = file.string();
            auto re = compile(g, one);
            o.dtype = re->outputs[0].dtype;
            o.srgb = re->outputs[0].srgb;
            o.file = file.string();
        }
        paths.push_back(outputPath(g, file.string(), a.outdir, false));
    }
    return paths;
}

/// "{graph}_{index}.png" with {graph} the graph's file stem, {index} the
/// variant's index (from 0), {line} its line, {output} the output's file stem,
/// {ext} its extension, {name} and any other key the variant has.
std::string expandName(const std::string& tmpl, const Graph& g, const OutputSpec& o, size_t index, size_t line,
                       const nlohmann::json& variant, const std::string& where) {
    std::string out;
    for (size_t i = 0; i < tmpl.size(); ++i) {
        if (tmpl[i] != '{') {
            out += tmpl[i];
            continue;
        }
        size_t close = tmpl.find('}', i);
        if (close == std::string::npos) throw Error(where, "unclosed { in --name " + tmpl);
        std::string key = tmpl.substr(i + 1, close - i - 1);
        std::filesystem::path file(o.file);
        if (key == "graph") out += std::filesystem::path(g.name()).stem().string();
        else if (key == "index") out += std::to_string(index);
        else if (key == "line") out += std::to_string(line);
        else if (key == "output") out += file.stem().string();
        else if (key == "node") out += o.kind == OutputSpec::Kind::Node ? o.node : file.stem().string();
        else if (key == "ext") out += file.extension().string().substr(file.extension().string().empty() ? 0 : 1);
        else if (variant.contains(key)) out += variant[key].is_string() ? variant[key].get<std::string>() : variant[key].dump();
        else {
            std::vector<std::string> known = {"graph", "index", "line", "output", "node", "ext", "name"};
            for (auto it = variant.begin(); it != variant.end(); ++it) known.push_back(it.key());
            const std::string near = closestMatch(key, known);
            throw Error(where, "--name uses {" + key + "}, which this variant does not have" +
                                   (near.empty() ? "" : "; did you mean {" + near + "}?"));
        }
        i = close;
    }
    return out;
}

namespace {

/// One variant line, compiled, with the files it will write.
struct PlannedVariant {
    nlohmann::json v;
    Graph g;
    std::unique_ptr<CompiledGraph> cg;
    std::vector<std::filesystem::path> paths;
};

PlannedVariant planVariant(const RenderArgs& a, const Graph& base, const CompileOptions& co, const std::string& text,
                           size_t line, size_t index, const std::string& where) {
    PlannedVariant pv{nlohmann::json(), base, nullptr, {}};
    try {
        pv.v = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        std::string m = e.what();
        auto colon = m.find("] ");
        throw Error("", "JSON error: " + (colon == std::string::npos ? m : m.substr(colon + 2)));
    }
    const nlohmann::json& v = pv.v;
    if (!v.is_object()) throw Error("", "a variant is an object of NODE.PARAM overrides, got " + v.dump());
    Graph& g = pv.g;
    for (auto it = v.begin(); it != v.end(); ++it) {
        if (it.key().find('.') == std::string::npos) continue;  // name and other fields
        g.set(it.key() + "=" + it.value().dump());
    }
    pv.cg = compile(g, co);
    if (!a.res.empty()) std::tie(pv.cg->scene.width, pv.cg->scene.height) = sizeOf(a.res).pair();
    const bool one = pv.cg->outputs.size() == 1;
    std::string tmpl = !a.name.empty() ? a.name
                       : v.contains("name") ? (one ? "{name}.{ext}" : "{name}_{output}.{ext}")
                                            : (one ? "{graph}_{index}.{ext}" : "{graph}_{index}_{output}.{ext}");
    // An output whose file the variant sets (\"outputs.0.file\": \"ok.exr\") is
    // named so, unless --name names them all.
    std::vector<bool> named(pv.cg->outputs.size(), false);
    if (a.name.empty())
        for (size_t i = 0; i < named.size(); ++i) named[i] = v.contains("outputs." + std::to_string(i) + ".file");
    pv.paths = nameOutputs(a, g, co, *pv.cg, tmpl, index, line, v, where, named);
    return pv;
}

/// A path's identity for "the same file": absolute and normalised.
std::string fileKey(const std::filesystem::path& p) {
    std::error_code ec;
    return std::filesystem::weakly_canonical(std::filesystem::absolute(p, ec), ec).lexically_normal().string();
}

}  // namespace

/// --shard K/N as (K, N); (0, 1) without it.
std::pair<size_t, size_t> shardOf(const RenderArgs& a) {
    if (a.shard.empty()) return {0, 1};
    Part p;
    std::string why;
    if (!parsePart(a.shard, p, why)) throw Error("--shard " + a.shard, why);  // tileCheck passed it already
    return {size_t(p.k), size_t(p.n)};
}

int runVariants(const RenderArgs& a, const Graph& base, const CompileOptions& co, std::vector<BakedVariant>* produced) {
    std::ifstream in(a.variants);
    if (!in) throw Error(a.variants, "cannot open: " + std::string(std::strerror(errno)));
    struct Line {
        std::string text, where;
        size_t line, index;
    };
    std::vector<Line> lines;
    {
        std::string text;
        size_t line = 0, index = 0;
        while (std::getline(in, text)) {
            ++line;
            if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
            lines.push_back({text, a.variants + ":" + std::to_string(line), line, index++});
        }
    }
    // First every line's files: two lines (or two outputs) naming the same
    // file would overwrite each other, so that stops the batch before
    // anything is written. Lines that fail here fail again, reported, below.
    {
        std::map<std::string, std::string> claimed;  // file -> the line that writes it
        size_t clashes = 0, unwritable = 0;
        for (const Line& l : lines) {
            std::vector<std::filesystem::path> paths;
            try {
                paths = planVariant(a, base, co, l.text, l.line, l.index, l.where).paths;
            } catch (const Error&) {
                continue;
            }
            try {
                checkWritable(paths);
            } catch (const Error& e) {
                std::fprintf(stderr, "texbake: error: %s: %s\n", l.where.c_str(), e.what());
                ++unwritable;
            }
            for (auto& p : paths) {
                auto [it, fresh] = claimed.emplace(fileKey(p), l.where);
                if (!fresh) {
                    std::fprintf(stderr, "texbake: error: %s: writes %s, as %s does (make --name or the names differ)\n",
                                 l.where.c_str(), p.string().c_str(), it->second.c_str());
                    ++clashes;
                }
            }
        }
        if (clashes || unwritable) {
            if (!a.quiet)
                std::fprintf(stderr, "0 variants baked: %s\n",
                             clashes ? (counted(clashes, "file") + " named twice").c_str()
                                     : (counted(unwritable, "line") + " with a file that cannot be written").c_str());
            return 1;
        }
    }
    size_t failed = 0, done = 0;
    const auto [shardK, shardN] = shardOf(a);
    for (const Line& l : lines) {
        if (l.index % shardN != shardK) continue;  // another shard's line (--shard K/N)
        const std::string& where = l.where;
        try {
            auto t0 = Clock::now();
            PlannedVariant pv = planVariant(a, base, co, l.text, l.line, l.index, where);
            const nlohmann::json& v = pv.v;
            checkOutputs(a, pv.g, *pv.cg, pv.paths, false);
            checkSize(a, *pv.cg);
            checkFormatSizes(pv.g, *pv.cg, bakeOptions(a, *pv.cg), pv.paths, false);
            bakeAndWrite(a, pv.g, *pv.cg, bakeOptions(a, *pv.cg), pv.paths, t0, l.index);
            if (produced)
                for (auto& p : pv.paths) {
                    std::string caption = v.contains("name") && v["name"].is_string() ? v["name"].get<std::string>() : "";
                    if (caption.empty())  // short key=value pairs, not raw JSON
                        for (auto it = v.begin(); it != v.end(); ++it) {
                            if (it.key() == "name") continue;
                            caption += (caption.empty() ? "" : " ") + it.key() + "=" +
                                       (it.value().is_string() ? it.value().get<std::string>() : it.value().dump());
                        }
                    produced->push_back({p, caption});
                }
            ++done;
        } catch (const Error& e) {
            // The line's place once: an error that already names it (a --name
            // template's) is not prefixed again.
            if (e.where().rfind(where, 0) == 0) std::fprintf(stderr, "texbake: error: %s\n", e.what());
            else std::fprintf(stderr, "texbake: error: %s: %s\n", where.c_str(), e.what());
            ++failed;
        }
    }
    if (!a.quiet) std::fprintf(stderr, "%s baked, %zu failed\n", counted(done, "variant").c_str(), failed);
    return failed ? 1 : 0;
}

CompileOptions compileOptions(const RenderArgs& a, const Graph& g) {
    CompileOptions co;
    co.reference = a.reference;
    co.onlyNode = a.node;
    co.onlyFile = a.output;
    co.dtype = a.dtype;
    co.encoding = a.encoding;
    co.format = a.format;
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
    std::map<std::string, size_t> claimed;
    for (size_t i = 0; i < p->paths.size(); ++i) {
        auto [it, fresh] = claimed.emplace(fileKey(p->paths[i]), i);
        if (!fresh)
            throw Error(g.name() + ": " + cg.outputs[i].pointer + "/file",
                        "\"" + cg.outputs[i].file + "\" is also written by " + cg.outputs[it->second].pointer);
    }
    checkSize(a, cg);
    checkFormatSizes(g, cg, p->bo, p->paths, fileFromCommandLine);
    checkWritable(p->paths);  // an unwritable folder fails now, not after the bake
    return p;
}

/// One graph: its outputs, or its --variants.
int run(const RenderArgs& a) {
    auto t0 = Clock::now();
    Graph g = loadWithOverrides(a.graph, a.sets);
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
            plans.push_back(planGraph(a, loadWithOverrides(file, a.sets), t0));
        } catch (const Error& e) {
            std::fprintf(stderr, "texbake: error: %s\n", e.what());
            ++failed;
        }
    }
    std::map<std::string, std::string> claimed;  // file -> the graph that writes it
    size_t clashes = 0;
    for (auto& p : plans)
        for (size_t i = 0; i < p->paths.size(); ++i) {
            auto [it, fresh] = claimed.emplace(fileKey(p->paths[i]), p->g.name());
            if (!fresh) {
                std::fprintf(stderr, "texbake: error: %s: %s/file: writes %s, as %s does (use --outdir per graph)\n",
                             p->g.name().c_str(), p->cg->outputs[i].pointer.c_str(), p->paths[i].string().c_str(),
                             it->second.c_str());
                ++clashes;
            }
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
            std::fprintf(stderr, "texbake: error: %s\n", e.what());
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

std::unique_ptr<CompiledGraph> checkRender(const Graph& g) {
    RenderArgs a;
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
    Graph g = loadWithOverrides(graph, {});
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
    addLimitOption(c, a->limits);
    c->add_flag("--allow-any-path", a->allowAnyPath, "let the graph's outputs leave its folder (absolute paths, ..)");
    c->add_option("--max-pixels", a->maxPixels, "refuse larger images (default 268435456 = 16384²; at most 2³²−1)")
        ->check(CLI::Range(1LL, 4294967295LL));
    auto q = c->add_flag("-q,--quiet", a->quiet, "print only errors: no progress bar, no clipping warnings, no batch summary");
    c->add_flag("--progress", a->progress, "a progress bar even when stderr is not a terminal")->excludes(q);
    c->callback([a, &status] {
        for (auto& l : a->limits) setLimit(l);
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

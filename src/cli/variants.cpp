// render --variants: a bake per line of a variants file, each line's
// overrides on the graph, its files named by --name's template (or the
// line's name), every line's files checked before any is baked, and
// --shard's share of the lines.

#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>

#include "core/atomic_files.h"
#include "cli/render.h"
#include "core/text_formats.h"
#include "io/formats.h"
#include "texbake/error.h"

namespace texbake::cli {

namespace {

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

/// One non-blank line of a variants file.
struct VariantLine {
    std::string text, where;  ///< the JSON, and FILE:LINE
    size_t line, index;       ///< its line number, and its index among the variants
};

}  // namespace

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

/// A path's identity for "the same file": absolute and normalised.
std::string fileKey(const std::filesystem::path& p) {
    std::error_code ec;
    return std::filesystem::weakly_canonical(std::filesystem::absolute(p, ec), ec).lexically_normal().string();
}


/// --shard K/N as (K, N); (0, 1) without it.
std::pair<size_t, size_t> shardOf(const RenderArgs& a) {
    if (a.shard.empty()) return {0, 1};
    Part p;
    std::string why;
    if (!parsePart(a.shard, p, why)) throw Error("--shard " + a.shard, why);  // tileCheck passed it already
    return {size_t(p.k), size_t(p.n)};
}

/// First every line's files: two lines (or two outputs) naming the same
/// file would overwrite each other, so that stops the batch before
/// anything is written. Lines that fail here fail again, reported, below.
/// False (each clash or unwritable file reported) when one is.
static bool claimFiles(const RenderArgs& a, const Graph& base, const CompileOptions& co, const std::vector<VariantLine>& lines) {
    FileClaims claims;
    size_t clashes = 0, unwritable = 0;
    for (const VariantLine& l : lines) {
        std::vector<std::filesystem::path> paths;
        try {
            paths = planVariant(a, base, co, l.text, l.line, l.index, l.where).paths;
        } catch (const Error&) {
            continue;
        }
        try {
            checkWritable(paths);
        } catch (const Error& e) {
            std::fprintf(stderr, "texbake: error: %s: %s\n", l.where.c_str(), flagged(e).c_str());
            ++unwritable;
        }
        for (auto& p : paths)
            if (const std::string* first = claims.claim(p, l.where)) {
                std::fprintf(stderr, "texbake: error: %s: writes %s, as %s does (make --name or the names differ)\n",
                             l.where.c_str(), p.string().c_str(), first->c_str());
                ++clashes;
            }
    }
    if (clashes || unwritable) {
        if (!a.quiet)
            std::fprintf(stderr, "0 variants baked: %s\n",
                         clashes ? (counted(clashes, "file") + " named twice").c_str()
                                 : (counted(unwritable, "line") + " with a file that cannot be written").c_str());
        return false;
    }
    return true;
}

int runVariants(const RenderArgs& a, const Graph& base, const CompileOptions& co, std::vector<BakedVariant>* produced) {
    std::ifstream in(a.variants);
    if (!in) throw Error(a.variants, "cannot open: " + std::string(std::strerror(errno)));
    std::vector<VariantLine> lines;
    {
        std::string text;
        size_t line = 0, index = 0;
        while (std::getline(in, text)) {
            ++line;
            if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
            lines.push_back({text, a.variants + ":" + std::to_string(line), line, index++});
        }
    }
    if (!claimFiles(a, base, co, lines)) return 1;
    size_t failed = 0, done = 0;
    const auto [shardK, shardN] = shardOf(a);
    for (const VariantLine& l : lines) {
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
            if (e.where().rfind(where, 0) == 0) std::fprintf(stderr, "texbake: error: %s\n", flagged(e).c_str());
            else std::fprintf(stderr, "texbake: error: %s: %s\n", where.c_str(), flagged(e).c_str());
            ++failed;
        }
    }
    if (!a.quiet) std::fprintf(stderr, "%s baked, %zu failed\n", counted(done, "variant").c_str(), failed);
    return failed ? 1 : 0;
}

}  // namespace texbake::cli

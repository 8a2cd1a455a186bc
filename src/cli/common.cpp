#include "cli/cli.h"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <iterator>

#include "io/formats.h"
#include "texbake/error.h"
#include "texbake/pbrt.h"
#include "core/limits.h"
#include "core/text_formats.h"
#include "texbake/version.h"

namespace texbake {

namespace cli {

CLI::Validator resolutionCheck() {
    return CLI::Validator(
        [](std::string& text) -> std::string {
            PixelSize s;
            std::string why;
            return parseSize(text, s, why) ? "" : why;
        },
        "WxH");
}

PixelSize sizeOf(const std::string& text) {
    PixelSize s;
    std::string why;
    if (!parseSize(text, s, why)) throw Error(text, why);
    return s;
}

CLI::Validator regionCheck() {
    return CLI::Validator(
        [](std::string& text) -> std::string {
            PixelRect r;
            std::string why;
            return parseRect(text, r, why) ? "" : why;
        },
        "X0,Y0,X1,Y1");
}

CLI::Validator tileCheck() {
    return CLI::Validator(
        [](std::string& text) -> std::string {
            Part p;
            std::string why;
            return parsePart(text, p, why) ? "" : why;
        },
        "K/N");
}

CLI::Option* addSetOption(CLI::App* c, std::vector<std::string>& sets) {
    return c
        ->add_option("--set", sets, "override a parameter: NODE.PARAM=JSON (repeatable, one assignment per --set)")
        ->allow_extra_args(false)
        ->check(CLI::Validator(
            [](std::string& text) -> std::string {
                try {
                    std::vector<std::string> path;
                    Graph::parseAssignment(text, path);
                } catch (const Error& e) {
                    return text + ": " + e.message();
                }
                return "";
            },
            "NODE.PARAM=JSON"));
}

CLI::Option* addLimitOption(CLI::App* c, std::vector<std::string>& lims) {
    return c
        ->add_option("--limit", lims,
                     "raise or lower a limit: NAME=N (image-texels, samples-per-pixel, nodes, depth, graph-bytes; "
                     "one per --limit)")
        ->allow_extra_args(false)
        ->check(CLI::Validator(
            [](std::string& text) -> std::string {
                Limits scratch;  // checked here, applied when the command runs (limitsFrom)
                std::string problem;
                try {
                    setLimit(scratch, text);
                } catch (const Error& e) {
                    problem = text + ": " + e.message();
                }
                return problem;
            },
            "NAME=N"));
}

Limits limitsFrom(const std::vector<std::string>& assignments) {
    Limits l;
    for (const std::string& a : assignments) setLimit(l, a);
    return l;
}

const OptionSpelling& flagSpelling() {
    static const OptionSpelling spell = [](const std::string& name, const std::string& value) {
        const std::string flag = name == "file" ? "-o" : "--" + name;
        return value.empty() ? flag : flag + " " + value;
    };
    return spell;
}

std::string flagged(const texbake::Error& e) { return e.spelled(flagSpelling()); }

std::string counted(size_t n, const std::string& noun) {
    return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

void checkStdinOnce(const std::vector<std::string>& graphs) {
    if (std::count(graphs.begin(), graphs.end(), "-") > 1)
        throw Error("-", "standard input can be read once; give - only once");
}

Graph loadWithOverrides(const std::string& file, const std::vector<std::string>& sets, const Limits& limits) {
    Graph g;
    if (file == "-") {
        // A graph on standard input: named <stdin> in messages; its relative
        // paths (images, outputs) start from the current folder.
        g = Graph::parse(readLimited(std::cin, "<stdin>", "graph", limits.graphBytes), "<stdin>", "");
    } else if (io::lowerExtension(file) == ".pbrt") {
        // A pbrt scene: its materials' textures, imported (texbake import-pbrt), read from the scene's folder.
        const std::filesystem::path scene(file);
        PbrtImportOptions o;
        o.graphDir = scene.parent_path();
        o.maxFileBytes = limits.graphBytes;
        g = Graph::parse(importPbrt(scene, o).graph.dump(2), file, scene.parent_path());
    } else {
        g = Graph::load(file, limits.graphBytes);
    }
    for (const std::string& s : sets) g.set(s);
    return g;
}

std::filesystem::path outputPath(const Graph& g, const std::string& file, const std::string& outdir,
                                 bool fromCommandLine) {
    std::filesystem::path f(file);
    if (fromCommandLine || f.is_absolute()) return f;
    if (!outdir.empty()) return std::filesystem::path(outdir) / f;
    return g.dir() / f;
}

}  // namespace cli
}  // namespace texbake

#pragma once
// One file per subcommand; each registers itself on the root app and sets
// `status` when it runs. Library errors propagate as texbake::Error.

#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "texbake/bake.h"
#include "texbake/compare.h"
#include "texbake/error.h"
#include "core/text_formats.h"
#include "texbake/graph.h"

namespace texbake::cli {

/// The whole command line, as the executable runs it: returns the exit
/// status; errors are one line on stderr.
int main(int argc, char** argv);

void addRender(CLI::App& app, int& status);
void addProbe(CLI::App& app, int& status);
void addValidate(CLI::App& app, int& status);
void addNodes(CLI::App& app, int& status);
void addDiff(CLI::App& app, int& status);
/// `texbake diff` also takes idiff's single-dash spellings (-fail, -warn, ...):
/// rewrites ARGS (the whole command line, args[1] == "diff") to texbake's, or
/// returns an error message for an idiff option texbake does not implement.
std::string idiffSpellings(std::vector<std::string>& args);
void addInfo(CLI::App& app, int& status);
void addStitch(CLI::App& app, int& status);
void addSchema(CLI::App& app, int& status);

struct BakedVariant {
    std::filesystem::path file;
    std::string caption;  ///< the variant's name, or its overrides
};

/// `render GRAPH --variants FILE --outdir DIR [--res WxH]`, collecting what it
/// wrote. Returns the exit status (1 if any variant failed).
int bakeVariants(const std::string& graph, const std::string& variants, const std::string& outdir,
                 const std::string& res, std::vector<BakedVariant>& produced);

void addSheet(CLI::App& app, int& status);
/// A contact sheet's caption parts: the provenance's overrides (a JSON array
/// of NODE.PARAM=JSON) as short key=value pairs, and a caption cut to
/// `chars` characters (never inside a UTF-8 sequence) with "…".
std::string shortOverrides(const std::string& overridesJson);
std::string ellipsized(const std::string& s, size_t chars);
void addBench(CLI::App& app, int& status);
void addImportPbrt(CLI::App& app, int& status);
void addServe(CLI::App& app, int& status);

/// WxH with positive integers: a malformed --res or --cell is a bad command
/// line (exit 2), found before anything is read.
CLI::Validator resolutionCheck();
/// A WxH the command line's resolutionCheck passed, as a size.
PixelSize sizeOf(const std::string& text);
/// X0,Y0,X1,Y1 integers with X0 < X1, Y0 < Y1 (whether it fits the image is
/// checked against the graph, exit 1).
CLI::Validator regionCheck();
/// K/N with 0 <= K < N.
CLI::Validator tileCheck();

/// Everything `render GRAPH` checks before it bakes (compile, output paths,
/// files written twice, sizes, formats' limits, writable folders), for
/// `validate`: the same function, so the two cannot disagree.
std::unique_ptr<CompiledGraph> checkRender(const Graph& g, const Limits& limits);

/// `render`'s options for a program that calls it (the Python module): each
/// as the command line's option of the same name, empty or 0 = not given.
struct RenderRequest {
    std::string outdir, node, output, res, region, dtype, encoding, format;
    int threads = 0, spp = 64;
    bool reference = false;
    long long maxPixels = 1LL << 28;
    Limits limits;  ///< as render's --limit
    /// After each tile, from any thread (throw to stop the bake).
    std::function<void(size_t, size_t)> onTile;
};

/// `texbake render` of one graph, quietly (no progress, no warnings):
/// the same checks, the same bytes; returns the files written. Throws Error.
std::vector<std::filesystem::path> renderFiles(const Graph& g, const RenderRequest& r);

/// One output's linear values before its dtype conversion, as 32-bit floats
/// (what `render --format exr --dtype float --encoding linear` writes),
/// keyed by the file the output names (for --node: the file render --node
/// would write). Same checks as render but nothing is written. Throws Error.
struct FloatOutput {
    std::string file;
    BakedImage image;
};
std::vector<FloatOutput> bakeFloat(const Graph& g, const RenderRequest& r, BakeStats* stats = nullptr);

/// What `texbake probe` prints, for NODE (empty: the node of a graph's one
/// output) at PIXEL "X,Y" or surface point UV "U,V". Throws Error.
nlohmann::ordered_json probeJson(const Graph& g, const std::string& node, const std::string& pixel,
                                 const std::string& uv, const std::string& res, const Limits& limits = {});

/// What `texbake diff --json A B` prints (its "exit" the exit status; 3 for
/// images of different sizes). Throws Error for a file that cannot be read.
nlohmann::ordered_json diffJson(const std::string& a, const std::string& b, const CompareThresholds& t);

/// What `texbake nodes --json` prints: every mapping kind and node type.
nlohmann::json nodesJson();

/// --set NODE.PARAM=JSON and --limit NAME=N, as every command takes them:
/// one value per occurrence (a graph after --set X is the graph, not a
/// second assignment), each checked as the command line is read (exit 2).
CLI::Option* addSetOption(CLI::App* c, std::vector<std::string>& sets);
CLI::Option* addLimitOption(CLI::App* c, std::vector<std::string>& limits);
/// The defaults with each --limit NAME=N applied in turn.
Limits limitsFrom(const std::vector<std::string>& assignments);

/// "1 file", "2 files": a count and its noun, in the plural where it is not 1.
std::string counted(size_t n, const std::string& noun);
/// An error's "<where>: <what>" with the run options it names written as
/// this command line's flags (region → --region, file → -o): what every
/// command prints after "texbake: error: ".
std::string flagged(const texbake::Error& e);
/// The spelling flagged uses: region → --region, file → -o.
const OptionSpelling& flagSpelling();

/// Loads GRAPH ("-": standard input; a .pbrt scene, imported) within
/// `limits`' graph bytes and applies every --set, in order.
Graph loadWithOverrides(const std::string& file, const std::vector<std::string>& sets, const Limits& limits);
/// Standard input holds one graph: "-" at most once among GRAPHS.
void checkStdinOnce(const std::vector<std::string>& graphs);

/// Where an output is written: -o paths as given (relative to the current
/// folder), graph outputs under --outdir or else the graph's folder.
std::filesystem::path outputPath(const Graph& g, const std::string& file, const std::string& outdir, bool fromCommandLine);

}  // namespace texbake::cli

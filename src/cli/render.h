#pragma once
// render's pieces shared by its graphs (cli/render.cpp) and its --variants
// (cli/variants.cpp): the command line as read, and the checks and bake
// every graph or variant goes through.

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "cli/cli.h"
#include "cli/render_report.h"
#include "texbake/bake.h"
#include "texbake/graph.h"

namespace texbake::cli {

struct RenderArgs {
    std::vector<std::string> graphs;  ///< as given; `graph` is the one being baked
    std::string graph, output, node, res, outdir, region, tile, shard, variants, name, format, dtype, encoding;
    std::vector<std::string> sets, limitArgs;  ///< --set, --limit as given
    Limits limits;                              ///< --limit applied to the defaults
    int threads = 0, spp = 64, compression = -1;
    bool reference = false, stats = false, json = false, quiet = false, progress = false, allowAnyPath = false;
    long long maxPixels = 1LL << 28;
    std::function<void(size_t, size_t)> onTile;  ///< a caller's, after the progress bar's
};

/// Bakes one compiled graph and writes its outputs to `paths` (`variant`:
/// the --variants line's index, for --stats).
void bakeAndWrite(const RenderArgs& a, const Graph& g, const CompiledGraph& cg, const BakeOptions& base,
                  const std::vector<std::filesystem::path>& paths, Clock::time_point t0, size_t variant);
/// The outputs' files: under the graph's folder or --outdir, none an input
/// image, none written twice (`fromCommandLine`: -o named it).
void checkOutputs(const RenderArgs& a, const Graph& g, const CompiledGraph& cg,
                  const std::vector<std::filesystem::path>& paths, bool fromCommandLine);
/// Each file's format takes an image of the size it will get.
void checkFormatSizes(const Graph& g, const CompiledGraph& cg, const BakeOptions& bo,
                      const std::vector<std::filesystem::path>& paths, bool fromCommandLine);
/// Refuses bakes whose images would not fit before anything is allocated.
void checkSize(const RenderArgs& a, const CompiledGraph& cg);
BakeOptions bakeOptions(const RenderArgs& a, const CompiledGraph& cg);

/// The files the outputs are written to when --name, --format or a variant
/// names them: TEMPLATE expanded per output, or the output's own file where
/// `keep[i]`; a new extension re-chooses the output's format.
std::vector<std::filesystem::path> nameOutputs(const RenderArgs& a, const Graph& g, const CompileOptions& co,
                                               CompiledGraph& cg, const std::string& tmpl, size_t index, size_t line,
                                               const nlohmann::json& v, const std::string& where,
                                               const std::vector<bool>& keep);
/// A path's identity for "the same file": absolute and normalised.
std::string fileKey(const std::filesystem::path& p);

/// The files a run will write and who writes each (an output, a graph, a
/// variants line): two writers of one file would overwrite each other.
class FileClaims {
  public:
    /// Claims `path` for `writer`: null, or the writer that claimed it first.
    const std::string* claim(const std::filesystem::path& path, const std::string& writer) {
        auto [it, fresh] = owners_.emplace(fileKey(path), writer);
        return fresh ? nullptr : &it->second;
    }

  private:
    std::map<std::string, std::string> owners_;  ///< fileKey → writer
};
/// --shard K/N as (K, N); (0, 1) without it.
std::pair<size_t, size_t> shardOf(const RenderArgs& a);

/// --variants FILE: one bake per line of NODE.PARAM overrides, every line's
/// files named and checked before any is baked; `produced` (for sheet) gets
/// each file written and its caption.
int runVariants(const RenderArgs& a, const Graph& base, const CompileOptions& co, std::vector<BakedVariant>* produced);

}  // namespace texbake::cli

#include "cli/cli.h"

#include "texbake/version.h"

namespace texbake {

namespace cli {

Graph loadWithOverrides(const std::string& file, const std::vector<std::string>& sets) {
    Graph g = Graph::load(file);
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

#include "cli/cli.h"

#include <algorithm>
#include <iostream>
#include <iterator>

#include "texbake/error.h"
#include "texbake/limits.h"
#include "texbake/version.h"

namespace texbake {

namespace cli {

void checkStdinOnce(const std::vector<std::string>& graphs) {
    if (std::count(graphs.begin(), graphs.end(), "-") > 1)
        throw Error("-", "standard input can be read once; give - only once");
}

Graph loadWithOverrides(const std::string& file, const std::vector<std::string>& sets) {
    Graph g;
    if (file == "-") {
        // A graph on standard input: named <stdin> in messages; its relative
        // paths (images, outputs) start from the current folder.
        std::string text;
        char buf[65536];
        while (std::cin.read(buf, sizeof buf) || std::cin.gcount() > 0) {
            text.append(buf, size_t(std::cin.gcount()));
            if (double(text.size()) > double(limits().graphBytes))
                throw Error("<stdin>", "is larger than " + std::to_string(limits().graphBytes) +
                                           " bytes (--limit graph-bytes=N); not a graph?");
        }
        g = Graph::parse(text, "<stdin>", "");
    } else {
        g = Graph::load(file);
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

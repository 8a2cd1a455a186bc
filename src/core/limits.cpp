#include "core/limits.h"

#include <cstdlib>
#include <istream>
#include <vector>

#include "texbake/error.h"

namespace texbake {

void setLimit(Limits& l, const std::string& a) {
    const std::string where = option("limit", a);
    auto eq = a.find('=');
    if (eq == std::string::npos) throw Error(where, "expected NAME=N");
    std::string name = a.substr(0, eq), value = a.substr(eq + 1);
    char* end = nullptr;
    long long v = std::strtoll(value.c_str(), &end, 10);
    if (value.empty() || *end || v < 1) throw Error(where, "expected a positive integer after =");
    const std::vector<std::string> names = {"image-texels", "samples-per-pixel", "nodes", "depth", "graph-bytes"};
    if (name == "image-texels") l.imageTexels = v;
    else if (name == "samples-per-pixel") l.samplesPerPixel = v;
    else if (name == "nodes") l.nodes = v;
    else if (name == "depth") l.depth = std::min<long long>(v, 100000);  // recursion: the stack bounds it
    else if (name == "graph-bytes") l.graphBytes = v;
    else
        throw Error(where, "unknown limit \"" + name + "\"" + didYouMean(name, names) +
                               " (choices: image-texels, samples-per-pixel, nodes, depth, graph-bytes)");
}

std::string readLimited(std::istream& in, const std::string& name, const std::string& what, long long maxBytes) {
    std::string text;
    char buf[65536];
    while (in.read(buf, sizeof buf) || in.gcount() > 0) {
        text.append(buf, size_t(in.gcount()));
        if (double(text.size()) > double(maxBytes))
            throw Error(name, "is larger than " + std::to_string(maxBytes) +
                                  " bytes (" + option("limit", "graph-bytes=N") + "); not a " + what + "?");
    }
    return text;
}

}  // namespace texbake

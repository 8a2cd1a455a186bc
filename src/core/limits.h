#pragma once
// The bounds that keep a hostile graph from crashing, hanging or exhausting
// the machine. Each has a default and can be raised (or lowered) from the
// command line with --limit NAME=N; docs/limits.md lists them.

#include <iosfwd>
#include <string>

namespace texbake {

struct Limits {
    long long imageTexels = 1LL << 28;      ///< width × height of an input image
    long long samplesPerPixel = 4096;       ///< nested supersampling product
    long long nodes = 100000;               ///< named nodes in a graph
    long long depth = 1000;                 ///< nesting of inline and referenced nodes
    long long graphBytes = 64LL << 20;      ///< size of a graph file
};

/// The process's limits (set before loading graphs; not thread-safe to change).
Limits& limits();

/// Applies "NAME=N" (image-texels, samples-per-pixel, nodes, depth, graph-bytes);
/// throws Error on anything else.
void setLimit(const std::string& assignment);

/// All of `in` (a graph or scene file, a pipe, standard input), read in
/// blocks and stopped past limits().graphBytes with Error(name, "is larger
/// than N bytes (--limit graph-bytes=N); not a <what>?"): the one reader of
/// graph-sized text, so a pipe (/dev/stdin, a FIFO) that has no size to
/// ask is bounded the same way as a file.
std::string readLimited(std::istream& in, const std::string& name, const std::string& what);

}  // namespace texbake

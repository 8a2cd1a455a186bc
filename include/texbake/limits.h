#pragma once
// The bounds a graph is held to (docs/limits.md), as a value: CompileOptions
// carries them, a graph or scene reader takes the byte limit. setLimit and
// readLimited (src/core/limits.h) apply them.

namespace texbake {

struct Limits {
    long long imageTexels = 1LL << 28;      ///< width × height of an input image
    long long samplesPerPixel = 4096;       ///< nested supersampling product
    long long nodes = 100000;               ///< named nodes in a graph
    long long depth = 1000;                 ///< nesting of inline and referenced nodes
    long long graphBytes = 64LL << 20;      ///< size of a graph file
};

}  // namespace texbake

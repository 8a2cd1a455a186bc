#pragma once
// Speed against error: every antialiasing choice of a scene, timed and
// compared with a reference whose own error is measured (N against 4N).

#include <filesystem>
#include <string>
#include <vector>

#include "texbake/graph.h"

namespace texbake {

/// One antialiasing choice: a label and the --set overrides that make it.
struct BenchMethod {
    std::string label;
    std::vector<std::string> sets;
};

struct BenchRow {
    std::string method;
    double nsPerSample = 0;  ///< evaluation only, per sample per thread, median of runs
    double samplesPerSecond = 0;
    double rmse = 0, psnr = 0, maxError = 0;  ///< against the reference, linear values
    std::vector<float> image;                 ///< linear float, for --images
};

struct BenchScene {
    std::string name;       ///< the graph's file stem
    int width = 0, height = 0, channels = 1;
    int refSpp = 0;         ///< the reference's samples per pixel (4N)
    double refSelfRmse = 0; ///< RMSE between the references at N and 4N
    std::vector<float> reference;
    std::vector<BenchRow> rows;
};

struct BenchOptions {
    int threads = 1;        ///< for the timed runs (the references use all cores)
    int runs = 3;
    int maxRefSpp = 16384;
    int width = 0, height = 0;  ///< 0: the graph's resolution
    bool keepImages = false;
};

/// The antialiasing choices that apply to the graph's nodes: checkerboard,
/// stripes, rings, wood and dots aamode; noise octave clamp; image filters.
/// One kind of node varies at a time, the others keep their defaults.
std::vector<BenchMethod> benchMethods(const Graph& graph);

/// Times and measures every method of the graph against its reference.
BenchScene benchScene(const Graph& graph, const BenchOptions& options);

}  // namespace texbake

#pragma once
// One sample of a compiled graph, exactly as a bake evaluates it, with its
// whole differential geometry (what `texbake probe` prints).

#include <string>
#include <vector>

#include "texbake/graph.h"
#include "texbake/vecmath.h"

namespace texbake {

struct ProbeSample {
    bool hit = true;   ///< false where a camera ray missed the surface (value = background)
    /// The pixel's share on the surface: below 1 where the plane's horizon
    /// crosses it, whose value is then the texture's and the background's
    /// blend in those shares (the sample moved onto the plane if its centre
    /// ray missed), as render stores it.
    double coverage = 1;
    int channels = 1;  ///< of the value: 1 or 3
    float value[3] = {0, 0, 0};
    /// The surface point: p, its normal, partials; (u, v) and their screen
    /// derivatives, as the textures see them.
    Vec3 p, n, dpdu, dpdv, dpdx, dpdy;
    double u = 0, v = 0, dudx = 0, dudy = 0, dvdx = 0, dvdy = 0;
    /// Every mapping the probed output reaches, by JSON Pointer: a 2D one's
    /// (s, t) and derivatives, or a 3D one's point and its differentials.
    struct MappingValue {
        std::string pointer;
        bool is3D = false;
        double s = 0, t = 0, dsdx = 0, dsdy = 0, dtdx = 0, dtdy = 0;  ///< 2D
        Vec3 p, dpdx, dpdy;                                              ///< 3D
    };
    std::vector<MappingValue> mappings;
    /// Every noise node the output reaches, by JSON Pointer: the octaves it
    /// was asked for and those its sum evaluated here (the footprint clamp).
    struct OctaveValue {
        std::string pointer;
        int asked = 0;
        double evaluated = 0;
    };
    std::vector<OctaveValue> octaves;
};

/// The graph's first output at pixel (x, y) of its resolution, through the
/// camera or the bake grid (compile with CompileOptions::onlyNode to probe
/// one node). Throws Error when (x, y) is outside the image.
ProbeSample probePixel(const CompiledGraph& graph, int x, int y);

/// The first output at surface point (u, v), with the bake grid's
/// differentials. Throws Error when the graph has a camera.
ProbeSample probeUV(const CompiledGraph& graph, double u, double v);

}  // namespace texbake

#pragma once
// Baking: tiles over threads, each tile evaluated in batches, converted to
// the output dtype as it finishes. Every pixel's value depends only on the
// pixel, never on the tile or the thread: output is bit-identical for any
// thread count and any region.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "texbake/graph.h"
#include "texbake/image.h"

namespace texbake {

struct BakeOptions {
    int threads = 0;          ///< 0: all cores
    bool reference = false;   ///< mean of `spp` stratified point samples per pixel
    int spp = 64;
    int tileSize = 64;        ///< tiles of about tileSize² pixels: squares, or on the plane bands the width across
    /// Window [x0, x1) × [y0, y1) of the full image; all zero = the whole image.
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    /// Called after each tile with (tiles done, tiles in all), from any thread.
    std::function<void(size_t, size_t)> onTile;
};


/// The values an output received before they were stored (linear, as
/// evaluated): what an integer file clips to [0, 1].
struct ValueRange {
    float lo = 0, hi = 0;          ///< finite values only; both 0 if none
    uint64_t values = 0;           ///< channel values stored
    uint64_t below = 0, above = 0; ///< < 0 and > 1
    uint64_t nonFinite = 0;        ///< NaN or ±inf
    bool any = false;              ///< lo/hi hold a finite value
    void merge(const ValueRange& o);
};

/// The range of a baked image's stored values (for float and half files,
/// what was evaluated, to the file's precision).
ValueRange rangeOf(const BakedImage& image);

struct BakeStats {
    double evalSeconds = 0;    ///< wall time of the tile loop
    double encodeSeconds = 0;  ///< summed over threads: float → dtype conversion
    /// Summed over threads: sample positions and the surface (rays, hits,
    /// differentials, or the bake grid).
    double geometrySeconds = 0;
    /// Summed over threads, per node the outputs reach (its JSON Pointer,
    /// in evaluation order): the time in its eval, mappings included. A
    /// node that evaluates its inputs itself (supersampling) counts them.
    std::vector<std::pair<std::string, double>> nodeSeconds;
    uint64_t samples = 0;      ///< texture evaluations (pixels × spp)
    int threads = 1;
    /// Per output; filled for integer outputs (the values before they were
    /// clipped). Float files hold their values: rangeOf(image) reads them.
    std::vector<ValueRange> ranges;
    /// Per noise node of the main program (its JSON Pointer): the octaves it
    /// was asked for and those its sum evaluated over the samples, after the
    /// footprint clamp (fractional where the clamp blends the last one).
    struct Octaves {
        std::string node;
        int asked = 0;
        double min = 0, mean = 0, max = 0;
    };
    std::vector<Octaves> octaves;
};

/// Bakes every output of `graph`. `graph` must have been compiled with
/// CompileOptions::reference equal to options.reference.
std::vector<BakedImage> bake(const CompiledGraph& graph, const BakeOptions& options, BakeStats* stats = nullptr);

/// The sRGB transfer curve (IEC 61966-2-1), linear → encoded.
float srgbEncode(float linear);
float srgbDecode(float encoded);
/// A linear value's 8-bit sRGB code as an 8-bit file stores it:
/// round(clamp(srgbEncode(v), 0, 1) · 255), NaN as 0. srgbEncode8Exact
/// computes it so; srgbEncode8 looks it up (same results, tested).
uint8_t srgbEncode8Exact(float linear);
uint8_t srgbEncode8(float linear);

/// Writes `image` to `path` through a temporary in the same folder and a
/// rename, so a failure never leaves a partial file or clobbers a good one.
/// `options` are the writer's settings, `metadata` string attributes added
/// to the file's header.
void writeImageAtomic(const std::filesystem::path& path, const BakedImage& image, const WriteOptions& options,
                      const std::vector<std::pair<std::string, std::string>>& metadata);

/// Writes all images, or (on any failure) none: every temporary is written
/// first, then all are renamed. `options` has one entry per image (a
/// compiled graph's outputs' `write`); `perImage`, if given, adds
/// attributes to each image in turn.
void writeImagesAtomic(const std::vector<std::filesystem::path>& paths, const std::vector<BakedImage>& images,
                       const std::vector<WriteOptions>& options, const Metadata& metadata,
                       const std::vector<Metadata>& perImage = {});

}  // namespace texbake

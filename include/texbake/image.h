#pragma once
// The image vocabulary every layer shares, below graphs and bakes: the
// sample types, a file's string attributes, an image as baked (its pixels
// in its file's dtype) and the settings a writer records beside them.

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace texbake {

/// A file's sample type.
enum class DType { UInt8, UInt16, Half, Float };

/// A file's string attributes, in order (texbake:version, Software, ...).
using Metadata = std::vector<std::pair<std::string, std::string>>;

/// The zlib level PNGs are written with unless the output or --compression
/// says otherwise (docs/performance.md has the measured trade-off).
constexpr int kDefaultPngLevel = 3;

/// How a file is written, apart from its pixels: an output's (OutputSpec::write)
/// or a command's own (diff's images, the bench's swatches).
struct WriteOptions {
    int compression = -1;  ///< PNG zlib level 0–9, −1 = kDefaultPngLevel
    /// "sRGB" or "Linear", recorded where readers look (oiio:ColorSpace;
    /// PNG's sRGB or gAMA chunk); empty: not recorded.
    std::string colorSpace;
    /// Tiled and MIP-mapped, with this wrap mode recorded.
    bool mipmap = false;
    std::string wrap;
};

/// One output, baked, in its file's dtype (row-major, channels interleaved).
struct BakedImage {
    int width = 0, height = 0, channels = 1;
    DType dtype = DType::UInt8;
    std::vector<uint8_t> bytes;
    /// The file's channel names ("R", "normal.G"); empty: Y or R, G, B.
    std::vector<std::string> channelNames;
    /// Per channel, when they differ (a layered EXR of half and float
    /// layers): `bytes` then holds float values, each already rounded to
    /// its channel's type; empty: every channel is `dtype`.
    std::vector<DType> channelTypes;
    size_t bytesPerValue() const;
    float valueAsFloat(size_t index) const;  ///< decoded back to float (no sRGB decode)
};

}  // namespace texbake

#pragma once
// The one table of image file formats and sample types. The graph parser,
// the writer, stitch, diff, the schema and the docs read it, so a format's
// rules (its extensions, what it can hold, its options) live in one place.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "texbake/image.h"  // DType

namespace texbake::io {

/// The most channels one output file may have (a layered EXR).
constexpr int kMaxFileChannels = 32;

struct ImageFormat {
    const char* name = "";                ///< for messages and docs: "PNG"
    const char* oiioName = "";            ///< OpenImageIO's format name: "png"
    std::vector<const char*> extensions;  ///< lower case, with the dot; matched case-insensitively
    std::vector<DType> dtypes;            ///< what it can hold; the first is the default
    bool compressionLevel = false;        ///< takes "compression" (a zlib level 0-9)
    const char* fileCompression = "";     ///< the codec texbake asks for, if any ("zip" for EXR)
    bool layers = false;                  ///< can hold named channels and layers ("layers", channel names)
    bool mipmaps = false;                 ///< can hold MIP levels / tiles ("mipmap": true)
    bool rgbOnly = false;                 ///< holds exactly three channels (RGB)
    int maxChannels = 4;                  ///< the most channels a file holds
    bool alpha = true;                    ///< holds a fourth (alpha) channel
    bool alwaysMipmap = false;            ///< always written tiled and MIP-mapped (.tx)
    int maxSide = 1 << 20;                ///< the widest and tallest image its writer takes (texbake's own bound: 2²⁰)
};

/// Every format texbake writes, in the order the docs list them.
const std::vector<ImageFormat>& imageFormats();

/// The format of a file name by its extension (case-insensitive), or null.
const ImageFormat* formatForPath(const std::filesystem::path& file);

/// ".png, .jpg, .tif, .exr, .hdr or .tx" (each format's first extension), for
/// messages and the schema.
std::string extensionList();
/// The file's extension in lower case, with the dot.
std::string lowerExtension(const std::filesystem::path& file);

bool holds(const ImageFormat& f, DType d);
/// Empty if a width × height image fits the format of `file`, else why not
/// ("PNG files are at most 1000000 pixels wide (libpng's limit); 1048576 asked"),
/// so that a command says so before the bake.
std::string sizeProblem(const std::filesystem::path& file, int width, int height);
/// "uint8, uint16" — what a format can hold, for messages.
std::string dtypeList(const ImageFormat& f);

/// The names of the sample types, indexed by DType.
const std::vector<std::string>& dtypeNames();
const char* dtypeName(DType d);
/// "uint8, uint16, half, float", for messages.
std::string dtypeChoices();
/// Parses "uint8" ... "float"; false if the name is none of them.
bool parseDType(const std::string& name, DType& out);

constexpr size_t dtypeBytes(DType d) {
    return d == DType::UInt8 ? 1 : d == DType::UInt16 || d == DType::Half ? 2 : 4;
}
/// Integer samples are sRGB-encoded by default, float ones linear.
constexpr bool isInteger(DType d) { return d == DType::UInt8 || d == DType::UInt16; }

}  // namespace texbake::io

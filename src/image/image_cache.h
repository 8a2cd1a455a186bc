#pragma once
// One copy of every image: read through io::ImageReader, decoded to linear float,
// its pyramid built once — on first use, under a once-flag, so nothing is
// read for `validate` and unreached images are never touched. Lookups into a
// built pyramid take no lock.

#include <filesystem>
#include <memory>
#include <mutex>
#include <string>

#include "image/mipmap.h"
#include "texbake/graph.h"

namespace texbake {

struct ImageInfo {
    std::string path;       ///< as resolved (the graph's folder + filename)
    int width = 0, height = 0;
    int fileChannels = 0;   ///< in the file
    int channels = 1;       ///< as a texture: 1 (float) or 3 (RGB)
    bool eightBit = false;  ///< 8-bit integer data (sRGB by default)
    bool taggedLinear = false;  ///< the file says it holds linear values (oiio:ColorSpace; a PNG's gAMA of 1)
};

/// How file values become linear values.
struct Decoding {
    enum Kind { SRGB, Linear, Gamma } kind = Linear;
    float gamma = 1;
};

class CachedImage {
  public:
    CachedImage(ImageInfo info, Decoding decoding) : info_(std::move(info)), decoding_(decoding) {}
    /// An in-memory image (Graph::array): its texels in place of a file's.
    CachedImage(ImageInfo info, Decoding decoding, std::shared_ptr<const ArrayImage> array)
        : info_(std::move(info)), decoding_(decoding), array_(std::move(array)) {}
    const ImageInfo& info() const { return info_; }
    /// The pyramid, read and built on the first call (any thread). If the
    /// pixels cannot be read, every call throws Error at `where` (the caller's
    /// location: graph file and JSON Pointer — one image may serve several graphs).
    const MipMap& mipmap(const std::string& where) const;

  private:
    ImageInfo info_;
    Decoding decoding_;
    std::shared_ptr<const ArrayImage> array_;  ///< null: read info_.path
    mutable std::once_flag once_;
    mutable std::unique_ptr<MipMap> mipmap_;
    mutable std::string error_;
};


/// Reads and checks the header of `path` (no cache). Throws Error at `where`
/// if the file is missing, unreadable, empty or too large.
ImageInfo readImageHeader(const std::filesystem::path& path, const std::string& where);

/// Reads the header of `path` and returns the shared cache entry for it and
/// `encoding` ("" for the file's default, "sRGB", "linear", "gamma <g>").
/// Throws Error at `where` if the file is missing, unreadable, empty or too large.
std::shared_ptr<CachedImage> openImage(const std::filesystem::path& path, const std::string& encoding,
                                       const std::string& where, const std::string& encodingWhere);

/// The cache entry of an in-memory image (not shared between graphs: the
/// array may change from one bake to the next). `name` labels messages.
/// Throws Error at `where` if it is empty or over the image-texels limit.
std::shared_ptr<CachedImage> openArrayImage(std::shared_ptr<const ArrayImage> array, const std::string& name,
                                            const std::string& encoding, const std::string& where,
                                            const std::string& encodingWhere);

/// Parses an encoding parameter; throws Error at `where` on anything else.
Decoding parseDecoding(const std::string& encoding, bool eightBit, bool taggedLinear, const std::string& where);

}  // namespace texbake

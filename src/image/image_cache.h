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

/// Which value a texel is (the image node's "channel"). Auto: the grey of a
/// 1- or 2-channel file, the RGB of the others. The rest make a float
/// texture: one channel (a grey file's grey for R, G and B; A the last
/// channel of a grey + alpha or RGBA file, read as stored); the mean of the
/// decoded R, G and B (pbrt-v4's float from an RGB image, bilinear); the
/// luminance 0.212671 R + 0.715160 G + 0.072169 B of the file's values,
/// then decoded (pbrt-v3's RGBSpectrum::y(), then its inverse gamma);
/// MeanOrAlpha: the alpha of a 4-channel file whose alpha is not 1
/// everywhere, else the mean (pbrt-v4's bilinear float lookup, which keeps
/// an RGBA file's alpha only then).
enum class ChannelChoice { Auto, R, G, B, A, Mean, Luminance, MeanOrAlpha };

class CachedImage {
  public:
    CachedImage(ImageInfo info, Decoding decoding, ChannelChoice choice)
        : info_(std::move(info)), decoding_(decoding), choice_(choice) {}
    /// An in-memory image (Graph::array): its texels in place of a file's.
    CachedImage(ImageInfo info, Decoding decoding, ChannelChoice choice, std::shared_ptr<const ArrayImage> array)
        : info_(std::move(info)), decoding_(decoding), choice_(choice), array_(std::move(array)) {}
    const ImageInfo& info() const { return info_; }
    /// The pyramid, read and built on the first call (any thread). If the
    /// pixels cannot be read, every call throws Error at `where` (the caller's
    /// location: graph file and JSON Pointer — one image may serve several graphs).
    const MipMap& mipmap(const std::string& where) const;

  private:
    ImageInfo info_;
    Decoding decoding_;
    ChannelChoice choice_;
    std::shared_ptr<const ArrayImage> array_;  ///< null: read info_.path
    mutable std::once_flag once_;
    mutable std::unique_ptr<MipMap> mipmap_;
    mutable std::string error_;
};


/// Reads and checks the header of `path` (no cache). Throws Error at `where`
/// if the file is missing, unreadable, empty or over `maxTexels` (Limits::imageTexels).
ImageInfo readImageHeader(const std::filesystem::path& path, long long maxTexels, const std::string& where);

/// Reads the header of `path` and returns the shared cache entry for it and
/// `encoding` ("" for the file's default, "sRGB", "linear", "gamma <g>").
/// Throws Error at `where` if the file is missing, unreadable, empty or over `maxTexels`.
std::shared_ptr<CachedImage> openImage(const std::filesystem::path& path, long long maxTexels, const std::string& encoding,
                                       const std::string& where, const std::string& encodingWhere,
                                       ChannelChoice choice = ChannelChoice::Auto, const std::string& choiceWhere = "");

/// The cache entry of an in-memory image (not shared between graphs: the
/// array may change from one bake to the next). `name` labels messages.
/// Throws Error at `where` if it is empty or over `maxTexels`.
std::shared_ptr<CachedImage> openArrayImage(std::shared_ptr<const ArrayImage> array, long long maxTexels,
                                            const std::string& name,
                                            const std::string& encoding, const std::string& where,
                                            const std::string& encodingWhere,
                                            ChannelChoice choice = ChannelChoice::Auto, const std::string& choiceWhere = "");

/// Parses an encoding parameter; throws Error at `where` on anything else.
Decoding parseDecoding(const std::string& encoding, bool eightBit, bool taggedLinear, const std::string& where);

}  // namespace texbake

#pragma once
// Reading image files, with every failure as one texbake error line. The
// only header through which texbake reads an image: what OpenImageIO (or
// any other library behind it) says of a file is handed on in texbake's own
// types, so no other part of texbake includes the image library.
//
// OIIO returns several lines for one failure (a truncated PNG gives "Read
// error: hit end of file", "PNG read error: IDAT: ...", "PNG library
// error"), and libpng also prints "libpng error: ..." straight to stderr;
// both are folded into one message here.

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "texbake/image.h"  // DType

namespace texbake::io {

/// What a file says of itself, before its pixels are read.
struct ImageHeader {
    int width = 0, height = 0, channels = 0;
    /// The sample type by its image-library name ("uint8", "half", "int32").
    std::string typeName;
    /// The type texbake reads the samples as: the file's where texbake has
    /// it, else float.
    DType dtype = DType::Float;
    std::vector<std::string> channelNames;  ///< one per channel (R, G, B, A; normal.R, …)
    /// Per channel, only when the channels' types differ (a layered EXR of
    /// half and float layers); empty otherwise.
    std::vector<DType> channelTypes;
    std::vector<std::string> channelTypeNames;  ///< per channel, always
    int tileWidth = 0, tileHeight = 0;          ///< 0: scanlines
    /// The file's metadata, each value as text, in the order the file has
    /// them ("texbake:graph_sha1", "oiio:ColorSpace", "Software").
    std::vector<std::pair<std::string, std::string>> attributes;
    /// The value of an attribute, "" if the file has none.
    std::string attribute(const std::string& name) const;
};

/// The first non-empty line of an image library's error text, trimmed ("" if none).
std::string oneLine(const std::string& text);

/// One image file, open for reading: first checked where a library would
/// trust a damaged file (PNG chunk lengths, a JPEG's IPTC block, OpenEXR
/// attribute sizes, each against the file's size), then read by texbake
/// (PNG, OpenEXR) or the image library. Failures throw Error(where, what +
/// ": " + the reason), e.g. "/nodes/img/filename: cannot read image a.png: Not a
/// PNG file".
class ImageReader {
  public:
    ImageReader(const std::string& path, const std::string& where, const std::string& what);
    ~ImageReader();
    ImageReader(const ImageReader&) = delete;
    ImageReader& operator=(const ImageReader&) = delete;

    const ImageHeader& header() const { return header_; }
    /// Reads the first image's first CHANNELS channels as TYPE into DATA
    /// (width × height × channels values, interleaved, rows top down), the
    /// fourth channel as stored (data, not a coverage the others are
    /// multiplied by).
    void read(int channels, DType type, void* data);
    /// MIP levels: OpenEXR's of the first image, or TIFF's subimages as
    /// maketx writes them; 1 for an image that is not tiled. (Looking for
    /// them leaves the library's record of a failed seek: ask after read.)
    int mipLevels();

  private:
    struct File;
    std::unique_ptr<File> file_;
    ImageHeader header_;
    std::string where_, what_;
};

}  // namespace texbake::io

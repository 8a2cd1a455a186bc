#pragma once
// PNG through libpng directly: the format most bakes write and most image
// nodes read, without the start-up of the whole image library (Debian's
// OpenImageIO loads ~260 shared libraries, ~0.4 s a process). Files are
// written as OpenImageIO 2.4 wrote them (the same chunks in the same order,
// the same zlib stream: tests/io/test_formats.cpp compares the bytes), and read
// as it read them (palettes and low bit depths expanded, 16 bits as uint16,
// values to float as v · (1/255) or v · (1/65535)).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "texbake/image.h"  // BakedImage, Metadata
#include "io/read.h"       // ImageHeader

namespace texbake::io {

/// The 8-byte PNG signature starts `head` (`size` bytes).
bool isPng(const unsigned char* head, size_t size);

/// Writes IMG (uint8 or uint16, 1–4 channels, not MIP-mapped) as a PNG:
/// IHDR, the colour space (sRGB + gAMA + cHRM for "sRGB", gAMA 1.0 for
/// "Linear"), oFFs, one tEXt per metadata entry and oiio:ColorSpace, the
/// pixels at OPTIONS' zlib level, its colour space. Failures throw Error(label, …).
void writePng(const std::filesystem::path& file, const BakedImage& img, const WriteOptions& options,
              const Metadata& metadata, const std::string& label);

/// A PNG (8 or 16 bits per sample, 1–4 channels): its header read on open,
/// its pixels decoded by the first read, so that a caller can refuse an
/// image over its limits before anything is decoded.
class PngFile {
  public:
    /// Throws Error(where, what + ": " + libpng's reason).
    PngFile(const std::string& path, const std::string& where, const std::string& what);
    const ImageHeader& header() const { return header_; }
    /// The first CHANNELS channels as TYPE: float, or the file's own type.
    void read(int channels, DType type, void* data);

  private:
    ImageHeader header_;
    std::vector<uint8_t> pixels_;  ///< rows top down, samples interleaved, native byte order (header_.dtype)
    std::string path_, where_, what_;
};

}  // namespace texbake::io

#pragma once
// OpenEXR through the OpenEXR library directly, for the files texbake
// writes most (one-level scanline images of half and float channels) and
// reads most, without the start-up of the whole image library. Written as
// OpenImageIO 2.4 wrote them (the same header attributes, ZIP, the same
// bytes: tests/io/test_exr.cpp); read as it read them (its channel order —
// layer, then R G B Y … A … Z, then name — its type names, Linear).
// Anything else (MIP-mapped writes, multi-part, deep, uint or subsampled
// channels, ripmaps) goes to the image library.

#include <filesystem>
#include <memory>
#include <string>

#include "texbake/image.h"  // BakedImage, Metadata
#include "io/read.h"       // ImageHeader

namespace texbake::io {

/// The 4-byte OpenEXR magic number starts `head`.
bool isExr(const unsigned char* head, size_t size);

/// Whether writeExr takes this image (not MIP-mapped, half or float).
bool exrWritesNatively(const BakedImage& img, const WriteOptions& options);

/// Writes IMG as a one-level scanline OpenEXR with ZIP compression, METADATA
/// as string attributes. Failures throw Error(label, …).
void writeExr(const std::filesystem::path& file, const BakedImage& img, const Metadata& metadata,
              const std::string& label);

/// An OpenEXR file open for reading, or (`handles()` false) one the image
/// library must read.
class ExrFile {
  public:
    ExrFile(const std::string& path, const std::string& where, const std::string& what);
    ~ExrFile();
    ExrFile(const ExrFile&) = delete;
    ExrFile& operator=(const ExrFile&) = delete;
    bool handles() const { return impl_ != nullptr; }
    const ImageHeader& header() const { return header_; }
    int mipLevels() const { return levels_; }
    void read(int channels, DType type, void* data);

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;  ///< null: the image library's file
    int levels_ = 1;
    ImageHeader header_;
    std::string path_, where_, what_;
};

}  // namespace texbake::io

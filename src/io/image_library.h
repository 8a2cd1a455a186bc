#pragma once
// The image library behind src/io: OpenImageIO, for every format texbake
// does not read and write itself (PNG it does: io/png.h). The texbake
// program does not link OpenImageIO: it loads it, as the module
// texbake-openimageio.so, the first time a file needs it — Debian's
// OpenImageIO brings ~260 shared libraries that cost ~0.4 s to load, which
// a `validate`, a PNG bake or a diff of PNGs then never pays. Programs
// linking the library (texbake::texbake) have it linked in.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "texbake/image.h"  // BakedImage, Metadata
#include "io/contact_sheet.h"
#include "io/read.h"

namespace texbake::io {

/// One file the library has open.
class LibraryFile {
  public:
    virtual ~LibraryFile() = default;
    virtual void read(int channels, DType type, void* data) = 0;
    virtual int mipLevels() = 0;
};

class ImageLibrary {
  public:
    virtual ~ImageLibrary() = default;
    /// Opens PATH, fills HEADER; errors as ImageReader's.
    virtual std::unique_ptr<LibraryFile> open(const std::string& path, const std::string& where,
                                              const std::string& what, ImageHeader& header) = 0;
    /// As writeImage (io/write.h).
    virtual void write(const std::filesystem::path& file, const BakedImage& img, const WriteOptions& options,
                       const Metadata& metadata, const std::string& label) = 0;
    /// As writeContactSheet (io/contact_sheet.h).
    virtual void contactSheet(const std::filesystem::path& file, const std::string& label, int width, int height,
                              int cellW, int cellH, const std::vector<SheetCell>& cells) = 0;
};

/// The library, linked in (oiio_linked.cpp) or loaded on first use
/// (oiio_loaded.cpp, the texbake program's); a failure to load it throws
/// Error naming the module.
ImageLibrary& imageLibrary();

/// OpenImageIO's implementation (oiio_read.cpp); the module's entry point
/// returns it.
ImageLibrary& openImageIO();

}  // namespace texbake::io

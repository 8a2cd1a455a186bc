#include "io/write.h"

#include "io/formats.h"
#include "io/image_library.h"
#include "io/exr.h"
#include "io/png.h"

namespace texbake::io {

void writeImage(const std::filesystem::path& file, const BakedImage& img, const Metadata& metadata,
                const std::string& label) {
    const ImageFormat* fmt = formatForPath(file);
    if (fmt && std::string(fmt->name) == "PNG" && !img.mipmap) return writePng(file, img, metadata, label);
    if (fmt && std::string(fmt->name) == "OpenEXR" && exrWritesNatively(img)) return writeExr(file, img, metadata, label);
    imageLibrary().write(file, img, metadata, label);
}

}  // namespace texbake::io

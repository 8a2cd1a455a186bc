#include "io/write.h"

#include <cstdlib>

#include "io/formats.h"
#include "io/image_library.h"
#include "io/exr.h"
#include "io/png.h"

namespace texbake::io {

bool sourceDate(std::tm& utc) {
    const char* epoch = std::getenv("SOURCE_DATE_EPOCH");
    if (!epoch || !*epoch) return false;
    char* end = nullptr;
    const long long t = std::strtoll(epoch, &end, 10);
    if (*end) return false;
    const std::time_t tt = std::time_t(t);
    utc = std::tm{};
    return gmtime_r(&tt, &utc) != nullptr;
}

std::string sourceDateText() {
    std::tm tm{};
    if (!sourceDate(tm)) return "";
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y:%m:%d %H:%M:%S", &tm);
    return buf;
}

void writeImage(const std::filesystem::path& file, const BakedImage& img, const WriteOptions& options,
                const Metadata& metadata, const std::string& label) {
    const ImageFormat* fmt = formatForPath(file);
    if (fmt && std::string(fmt->name) == "PNG" && !options.mipmap) return writePng(file, img, options, metadata, label);
    if (fmt && std::string(fmt->name) == "OpenEXR" && exrWritesNatively(img, options))
        return writeExr(file, img, metadata, label);
    imageLibrary().write(file, img, options, metadata, label);
}

}  // namespace texbake::io

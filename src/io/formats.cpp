#include "io/formats.h"

#include <cctype>
#include <utility>

namespace texbake::io {

namespace {

/// A format that takes these extensions and dtypes (the first the
/// default), and no option beyond ImageFormat's defaults.
ImageFormat format(const char* name, const char* oiioName, std::vector<const char*> extensions,
                   std::vector<DType> dtypes) {
    ImageFormat f;
    f.name = name;
    f.oiioName = oiioName;
    f.extensions = std::move(extensions);
    f.dtypes = std::move(dtypes);
    return f;
}

}  // namespace

const std::vector<ImageFormat>& imageFormats() {
    using D = DType;
    static const std::vector<ImageFormat> formats = [] {
        ImageFormat png = format("PNG", "png", {".png"}, {D::UInt8, D::UInt16});
        png.compressionLevel = true;
        png.maxSide = 1000000;  // libpng's default user limit (PNG_USER_WIDTH_MAX, PNG_USER_HEIGHT_MAX)

        ImageFormat jpeg = format("JPEG", "jpeg", {".jpg", ".jpeg"}, {D::UInt8});
        jpeg.maxChannels = 3;
        jpeg.alpha = false;
        jpeg.maxSide = 65500;  // libjpeg's JPEG_MAX_DIMENSION (the format's 16-bit fields would allow 65535)

        // Debian 12's OpenImageIO writes a TIFF asked for half as 32-bit
        // float: half is refused rather than silently doubled.
        ImageFormat tiff = format("TIFF", "tiff", {".tif", ".tiff"}, {D::UInt8, D::UInt16, D::Float});
        tiff.mipmaps = true;

        ImageFormat exr = format("OpenEXR", "openexr", {".exr"}, {D::Half, D::Float});
        exr.fileCompression = "zip";
        exr.layers = true;
        exr.mipmaps = true;
        exr.maxChannels = kMaxFileChannels;

        // Radiance RGBE holds three channels only: a float node is written as grey RGB.
        ImageFormat hdr = format("HDR", "hdr", {".hdr"}, {D::Float});
        hdr.rgbOnly = true;
        hdr.maxChannels = 3;
        hdr.alpha = false;

        // A tiled, MIP-mapped TIFF as maketx writes it, for renderers' texture systems.
        ImageFormat tx = format("TX", "tiff", {".tx"}, {D::UInt8, D::UInt16, D::Float});
        tx.mipmaps = true;
        tx.alwaysMipmap = true;

        return std::vector<ImageFormat>{png, jpeg, tiff, exr, hdr, tx};
    }();
    return formats;
}

const ImageFormat* formatForPath(const std::filesystem::path& file) {
    const std::string ext = lowerExtension(file);
    for (const ImageFormat& f : imageFormats())
        for (const char* e : f.extensions)
            if (ext == e) return &f;
    return nullptr;
}

std::string extensionList() {
    const auto& all = imageFormats();
    std::string s;
    for (size_t i = 0; i < all.size(); ++i)
        s += (i == 0 ? "" : i + 1 == all.size() ? " or " : ", ") + std::string(all[i].extensions.front());
    return s;
}

std::string lowerExtension(const std::filesystem::path& file) {
    std::string ext = file.extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

std::string sizeProblem(const std::filesystem::path& file, int width, int height) {
    const ImageFormat* f = formatForPath(file);
    if (!f || (width <= f->maxSide && height <= f->maxSide)) return {};
    const bool wide = width > f->maxSide;
    const char* why = std::string(f->name) == "PNG" ? " (libpng's limit)" : std::string(f->name) == "JPEG" ? " (libjpeg's limit)" : "";
    return std::string(f->name) + " files are at most " + std::to_string(f->maxSide) + " pixels " +
           (wide ? "wide" : "tall") + why + "; this one would be " + std::to_string(width) + "x" +
           std::to_string(height) + " (use .exr or .tif)";
}

bool holds(const ImageFormat& f, DType d) {
    for (DType a : f.dtypes)
        if (a == d) return true;
    return false;
}

std::string dtypeList(const ImageFormat& f) {
    std::string s;
    for (DType a : f.dtypes) s += (s.empty() ? "" : ", ") + std::string(dtypeName(a));
    return s;
}

const std::vector<std::string>& dtypeNames() {
    static const std::vector<std::string> names = {"uint8", "uint16", "half", "float"};
    return names;
}

std::string dtypeChoices() {
    std::string s;
    for (const std::string& n : dtypeNames()) s += (s.empty() ? "" : ", ") + n;
    return s;
}

const char* dtypeName(DType d) { return dtypeNames()[size_t(d)].c_str(); }

bool parseDType(const std::string& name, DType& out) {
    for (size_t i = 0; i < dtypeNames().size(); ++i)
        if (dtypeNames()[i] == name) {
            out = DType(i);
            return true;
        }
    return false;
}

}  // namespace texbake::io

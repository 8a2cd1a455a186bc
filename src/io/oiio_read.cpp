// OpenImageIO behind io::ImageLibrary: reading (here), writing
// (oiio_write.cpp) and the contact sheet (oiio_sheet.cpp). Built into the
// library for programs that link it, and into the module the texbake
// program loads on first use (oiio_module.cpp).

#include <fcntl.h>
#include <unistd.h>

#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <fstream>
#include <mutex>

#include "texbake/error.h"
#include "io/image_library.h"
#include "io/provenance_text.h"

#include <nlohmann/json.hpp>
#include "io/oiio_types.h"

namespace texbake::io {

namespace {

/// While alive, what libraries write straight to file descriptor 2 is
/// discarded (libpng's default error handler prints what OIIO then returns
/// through geterror(), which goes into texbake's own message). Nested and
/// concurrent readers share one redirection; texbake itself prints nothing
/// while an image is being read.
class LibraryOutputQuiet {
  public:
    LibraryOutputQuiet() {
        std::lock_guard<std::mutex> lock(mutex());
        if (depth()++ > 0) return;
        std::fflush(stderr);
        saved() = ::dup(2);
        const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
        if (saved() >= 0 && null >= 0) ::dup2(null, 2);
        if (null >= 0) ::close(null);
    }
    ~LibraryOutputQuiet() {
        std::lock_guard<std::mutex> lock(mutex());
        if (--depth() > 0) return;
        std::fflush(stderr);
        if (saved() >= 0) {
            ::dup2(saved(), 2);
            ::close(saved());
        }
        saved() = -1;
    }
    LibraryOutputQuiet(const LibraryOutputQuiet&) = delete;
    LibraryOutputQuiet& operator=(const LibraryOutputQuiet&) = delete;

  private:
    static std::mutex& mutex() {
        static std::mutex m;
        return m;
    }
    static int& depth() {
        static int d = 0;
        return d;
    }
    static int& saved() {
        static int fd = -1;
        return fd;
    }
};

std::string reason(const std::string& oiioText) {
    std::string r = oneLine(oiioText);
    return r.empty() ? "the file is not a readable image" : r;
}


class OiioFile final : public LibraryFile {
  public:
    OiioFile(const std::string& path, const std::string& where, const std::string& what, ImageHeader& header);
    void read(int channels, DType type, void* data) override;
    int mipLevels() override;

  private:
    std::unique_ptr<OIIO::ImageInput> in_;
    std::string where_, what_;
};

OiioFile::OiioFile(const std::string& path, const std::string& where, const std::string& what, ImageHeader& h)
    : where_(where), what_(what) {
    std::string error;
    {
        LibraryOutputQuiet quiet;
        // Values as stored: a fourth channel is data (a packed mask), not a
        // coverage to multiply the others by (OIIO premultiplies by default).
        OIIO::ImageSpec config;
        config.attribute("oiio:UnassociatedAlpha", 1);
        in_ = OIIO::ImageInput::open(path, &config);
        if (!in_) error = OIIO::geterror();
    }
    if (!in_) throw Error(where, what + ": " + reason(error));
    const OIIO::ImageSpec& spec = in_->spec();
    h.width = spec.width;
    h.height = spec.height;
    h.channels = spec.nchannels;
    h.typeName = spec.format.c_str();
    h.dtype = dtypeOf(spec.format);
    for (int c = 0; c < spec.nchannels; ++c) {
        h.channelNames.push_back(spec.channel_name(c));
        h.channelTypeNames.push_back(spec.channelformat(c).c_str());
    }
    for (const OIIO::TypeDesc& t : spec.channelformats) h.channelTypes.push_back(dtypeOf(t));
    h.tileWidth = spec.tile_width;
    h.tileHeight = spec.tile_height;
    for (const auto& p : spec.extra_attribs) h.attributes.emplace_back(p.name().string(), p.get_string());
    // The provenance a format without arbitrary attributes holds in its
    // ImageDescription (io/provenance_text.h), as the attributes it stands for.
    std::string d = spec.get_string_attribute("ImageDescription");
    if (std::string(in_->format_name()) == "hdr") {
        // Radiance: the header's TEXBAKE_PROVENANCE line, up to its first blank line.
        std::ifstream f(path, std::ios::binary);
        std::string line;
        for (int n = 0; n < 64 && std::getline(f, line) && !line.empty(); ++n)
            if (line.rfind(std::string(kHdrProvenanceVariable) + "=", 0) == 0)
                d = kProvenanceMark + line.substr(std::string(kHdrProvenanceVariable).size() + 1);
    }
    if (d.rfind(kProvenanceMark, 0) == 0) {
        try {
            const nlohmann::json j = nlohmann::json::parse(d.substr(std::string(kProvenanceMark).size()));
            if (j.is_object())
                for (auto it = j.begin(); it != j.end(); ++it)
                    if (it.key().rfind("texbake:", 0) == 0 && it.value().is_string())
                        h.attributes.emplace_back(it.key(), it.value().get<std::string>());
        } catch (const nlohmann::json::exception&) {  // not ours after all: left as text
        }
    }
}

int OiioFile::mipLevels() {
    if (in_->spec().tile_width <= 0) return 1;
    OIIO::ImageInput& in = *in_;
    int levels = 1;
    while (in.seek_subimage(0, levels)) ++levels;
    if (levels == 1)
        while (in.seek_subimage(levels, 0)) ++levels;
    in.seek_subimage(0, 0);
    return levels;
}

void OiioFile::read(int channels, DType type, void* data) {
    bool ok;
    std::string error;
    OIIO::ImageInput& in = *in_;
    {
        LibraryOutputQuiet quiet;
        // OIIO 2.4 can return true and still record an error (a TIFF whose
        // strips are cut short reads "successfully", the missing rows as
        // zeros): an error recorded is a failed read.
        ok = in.read_image(0, 0, 0, channels, oiioType(type), data) && !in.has_error();
        if (!ok) error = in.geterror();
    }
    if (!ok) throw Error(where_, what_ + ": " + reason(error));
}

class OpenImageIO final : public ImageLibrary {
  public:
    std::unique_ptr<LibraryFile> open(const std::string& path, const std::string& where, const std::string& what,
                                      ImageHeader& header) override {
        return std::make_unique<OiioFile>(path, where, what, header);
    }
    void write(const std::filesystem::path& file, const BakedImage& img, const WriteOptions& options,
               const Metadata& metadata, const std::string& label) override {
        oiioWrite(file, img, options, metadata, label);
    }
    void contactSheet(const std::filesystem::path& file, const std::string& label, int width, int height, int cellW,
                      int cellH, const std::vector<SheetCell>& cells) override {
        oiioContactSheet(file, label, width, height, cellW, cellH, cells);
    }
};

}  // namespace

ImageLibrary& openImageIO() {
    static OpenImageIO library;
    return library;
}

}  // namespace texbake::io

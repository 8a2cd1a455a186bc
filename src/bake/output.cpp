// Writing images through OpenImageIO, atomically: temporary, then rename.

#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <atomic>
#include <functional>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <ctime>

#include "texbake/bake.h"
#include "texbake/error.h"
#include "io/formats.h"
#include "io/oiio_types.h"
#include "io/read.h"

namespace texbake {

namespace {

using io::oiioType;

/// A sibling of `path` that keeps its extension (OpenImageIO picks the
/// format by extension): dir/.name.texbake-PID-N.ext
std::filesystem::path temporaryFor(const std::filesystem::path& path, int n) {
    std::string name = "." + path.stem().string() + ".texbake-" + std::to_string(::getpid()) + "-" +
                       std::to_string(n) + path.extension().string();
    return path.parent_path() / name;
}

/// Files carry no wall-clock time, so the same graph gives the same file
/// bytes; SOURCE_DATE_EPOCH (the reproducible-builds convention) sets one.
/// OpenImageIO omits an empty DateTime instead of stamping the current time.
std::string reproducibleDateTime() {
    const char* epoch = std::getenv("SOURCE_DATE_EPOCH");
    if (!epoch || !*epoch) return "";
    char* end = nullptr;
    long long t = std::strtoll(epoch, &end, 10);
    if (*end) return "";
    std::time_t tt = std::time_t(t);
    std::tm tm{};
    gmtime_r(&tt, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y:%m:%d %H:%M:%S", &tm);
    return buf;
}

void writeOne(const std::filesystem::path& file, const BakedImage& img,
              const std::vector<std::pair<std::string, std::string>>& metadata, const std::string& label) {
    // The format comes from the table (extensions case-insensitive), not
    // from OpenImageIO's reading of the name, so every option below applies.
    const io::ImageFormat* fmt = io::formatForPath(file);
    if (!fmt) throw Error(label, "unknown image format (use " + io::extensionList() + ")");
    auto out = OIIO::ImageOutput::create(fmt->oiioName);
    if (!out) throw Error(label, "cannot write this format: " + io::oneLine(OIIO::geterror()));
    if (fmt->rgbOnly == 3 && img.channels == 1) {
        // Grey → RGB for a three-channel-only format (HDR).
        BakedImage rgb = img;
        rgb.channels = 3;
        const size_t bpv = img.bytesPerValue(), n = size_t(img.width) * img.height;
        rgb.bytes.resize(n * 3 * bpv);
        for (size_t i = 0; i < n; ++i)
            for (int c = 0; c < 3; ++c) std::memcpy(&rgb.bytes[(i * 3 + c) * bpv], &img.bytes[i * bpv], bpv);
        writeOne(file, rgb, metadata, label);
        return;
    }
    OIIO::ImageSpec spec(img.width, img.height, img.channels, oiioType(img.dtype));
    if (img.channels == 3) spec.channelnames = {"R", "G", "B"};
    else spec.channelnames = {"Y"};
    for (auto& [k, v] : metadata) spec.attribute(k, v);
    // OpenImageIO writes PNG's sRGB chunk for "sRGB" and gAMA 1.0 for "Linear".
    if (!img.colorSpace.empty()) spec.attribute("oiio:ColorSpace", img.colorSpace);
    spec.attribute("DateTime", reproducibleDateTime());
    if (fmt->compressionLevel)
        spec.attribute("png:compressionLevel", img.compression >= 0 ? img.compression : kDefaultPngLevel);
    if (*fmt->fileCompression) spec.attribute("compression", fmt->fileCompression);
    if (!out->open(file.string(), spec)) throw Error(label, "cannot open for writing: " + io::oneLine(out->geterror()));
    if (!out->write_image(oiioType(img.dtype), img.bytes.data())) {
        std::string e = io::oneLine(out->geterror());
        out->close();
        throw Error(label, "write failed: " + e);
    }
    if (!out->close()) throw Error(label, "write failed: " + io::oneLine(out->geterror()));
}

// Temporaries being written, for the SIGINT/SIGTERM handler: a fixed table
// of C strings, so the handler needs no lock and no allocation.
constexpr int kMaxTemps = 64;
char gTemps[kMaxTemps][4096];
std::atomic<int> gTempUsed[kMaxTemps];

int registerTemp(const std::string& path) {
    for (int i = 0; i < kMaxTemps; ++i) {
        int expected = 0;
        if (path.size() < sizeof gTemps[i] && gTempUsed[i].compare_exchange_strong(expected, 2)) {
            std::memcpy(gTemps[i], path.c_str(), path.size() + 1);
            gTempUsed[i] = 1;
            return i;
        }
    }
    return -1;
}

void unregisterTemp(int slot) {
    if (slot >= 0) gTempUsed[slot] = 0;
}

extern "C" void removeTempsAndDie(int sig) {
    for (int i = 0; i < kMaxTemps; ++i)
        if (gTempUsed[i] == 1) ::unlink(gTemps[i]);
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

}  // namespace

void installInterruptCleanup() {
    std::signal(SIGINT, removeTempsAndDie);
    std::signal(SIGTERM, removeTempsAndDie);
}

void writeFilesAtomic(const std::vector<std::filesystem::path>& paths,
                      const std::function<void(size_t, const std::filesystem::path&)>& write) {
    std::vector<std::filesystem::path> temps;
    std::vector<int> slots;
    std::vector<std::filesystem::path> madeDirs;  // folders this call created, deepest last
    auto cleanup = [&] {
        std::error_code ec;
        for (auto& t : temps) std::filesystem::remove(t, ec);
        for (int s : slots) unregisterTemp(s);
        // A failed write leaves no trace, not even the folders made for it
        // (remove() only takes them while they are empty).
        for (auto d = madeDirs.rbegin(); d != madeDirs.rend(); ++d) std::filesystem::remove(*d, ec);
    };
    try {
        for (size_t i = 0; i < paths.size(); ++i) {
            std::error_code ec;
            auto dir = paths[i].parent_path();
            if (!dir.empty() && !std::filesystem::is_directory(dir, ec)) {
                // Missing folders are made, parents first, as `mkdir -p` does.
                std::vector<std::filesystem::path> chain;
                for (auto d = dir; !d.empty() && !std::filesystem::exists(d, ec); d = d.parent_path()) {
                    chain.push_back(d);
                    if (d == d.parent_path()) break;
                }
                for (auto c = chain.rbegin(); c != chain.rend(); ++c) {
                    if (!std::filesystem::create_directory(*c, ec) && !std::filesystem::is_directory(*c))
                        throw Error(paths[i].string(), "cannot create the folder " + c->string() +
                                                           (ec ? ": " + ec.message() : ""));
                    madeDirs.push_back(*c);
                }
                if (!std::filesystem::is_directory(dir, ec))
                    throw Error(paths[i].string(), dir.string() + " is not a folder");
            }
            if (std::filesystem::is_directory(paths[i], ec))
                throw Error(paths[i].string(), "is a directory");
            temps.push_back(temporaryFor(paths[i], int(i)));
            slots.push_back(registerTemp(temps.back().string()));
            write(i, temps.back());
        }
        for (size_t i = 0; i < paths.size(); ++i) {
            std::error_code ec;
            std::filesystem::rename(temps[i], paths[i], ec);
            if (ec) throw Error(paths[i].string(), "cannot rename the finished file into place: " + ec.message());
        }
        for (int s : slots) unregisterTemp(s);
    } catch (...) {
        cleanup();
        throw;
    }
}

void writeImagesAtomic(const std::vector<std::filesystem::path>& paths, const std::vector<BakedImage>& images,
                       const Metadata& metadata, const std::vector<Metadata>& perImage) {
    writeFilesAtomic(paths, [&](size_t i, const std::filesystem::path& temp) {
        Metadata md = metadata;
        if (i < perImage.size()) md.insert(md.end(), perImage[i].begin(), perImage[i].end());
        writeOne(temp, images[i], md, paths[i].string());
    });
}

void writeImageAtomic(const std::filesystem::path& path, const BakedImage& image,
                      const std::vector<std::pair<std::string, std::string>>& metadata) {
    writeImagesAtomic({path}, {image}, metadata);
}

}  // namespace texbake

#include "image/image_cache.h"

#include <cctype>
#include <cmath>
#include <map>

#include "texbake/bake.h"
#include "texbake/error.h"
#include "core/limits.h"
#include "io/read.h"

namespace texbake {

namespace {
std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}
}  // namespace

Decoding parseDecoding(const std::string& given, bool eightBit, bool taggedLinear, const std::string& where) {
    Decoding d;
    const std::string e = lower(given);  // names in any case: sRGB, srgb, SRGB, Linear, ...
    // Where the graph says nothing, a file tagged linear (a PNG's gAMA of 1,
    // oiio:ColorSpace "Linear") is read as linear; otherwise 8-bit files are
    // sRGB and the rest linear, as pbrt reads them.
    if (e.empty()) d.kind = taggedLinear ? Decoding::Linear : eightBit ? Decoding::SRGB : Decoding::Linear;
    else if (e == "srgb") d.kind = Decoding::SRGB;
    else if (e == "linear") d.kind = Decoding::Linear;
    else if (e.rfind("gamma ", 0) == 0) {
        char* end = nullptr;
        d.gamma = std::strtof(e.c_str() + 6, &end);
        if (end == e.c_str() + 6 || *end || !(d.gamma > 0) || !std::isfinite(d.gamma) || d.gamma > 100)
            throw Error(where, "expected \"gamma <g>\" with 0 < g <= 100, got \"" + e + "\"");
        d.kind = Decoding::Gamma;
    } else {
        throw Error(where, "unknown encoding \"" + e + "\"" +
                               didYouMean(closestMatch(e, std::vector<std::string>{"sRGB", "linear"})) +
                               " (choices: sRGB, linear, gamma <g>)");
    }
    return d;
}

const MipMap& CachedImage::mipmap(const std::string& where) const {
    std::call_once(once_, [this] {
        const std::string what = "cannot read image " + info_.path;
        try {
            const int nc = info_.fileChannels, w = info_.width, h = info_.height;
            // 1 channel: float; 2: grey + alpha, the grey; 3: RGB; 4+: the
            // first three. Only those are read (a file may have many more).
            const int out = info_.channels;
            std::vector<float> texels(size_t(w) * h * out);
            if (array_) {
                for (size_t i = 0; i < size_t(w) * h; ++i)
                    for (int c = 0; c < out; ++c) texels[i * out + c] = array_->texels[i * nc + c];
            } else {
                io::ImageReader in(info_.path, "", what);
                if (in.header().width != w || in.header().height != h || in.header().channels != nc)
                    throw Error("", "image " + info_.path + " changed while the graph was being baked");
                in.read(out, DType::Float, texels.data());
            }
            for (size_t i = 0; i < size_t(w) * h; ++i)
                for (int c = 0; c < out; ++c) {
                    float v = texels[i * out + c];
                    if (!std::isfinite(v)) v = 0;  // documented: non-finite texels read as 0
                    switch (decoding_.kind) {
                        case Decoding::SRGB: v = srgbDecode(v); break;
                        case Decoding::Gamma: v = v > 0 ? std::pow(v, decoding_.gamma) : v; break;
                        case Decoding::Linear: break;
                    }
                    texels[i * out + c] = v;
                }
            mipmap_ = std::make_unique<MipMap>(w, h, out, std::move(texels));
        } catch (const Error& e) {
            error_ = e.message();
        } catch (const std::exception& e) {
            error_ = what + ": " + e.what();
        }
    });
    if (!mipmap_) throw Error(where, error_);
    return *mipmap_;
}

ImageInfo readImageHeader(const std::filesystem::path& path, const std::string& where) {
    std::error_code ec;
    const std::string p = path.string();
    if (std::filesystem::is_directory(path, ec)) throw Error(where, p + " is a directory, not an image");
    if (!std::filesystem::exists(path, ec)) throw Error(where, "no image file " + p);
    if (std::filesystem::is_regular_file(path, ec) && std::filesystem::file_size(path, ec) == 0)
        throw Error(where, "image " + p + " is an empty file");
    const io::ImageReader in(p, where, "cannot read image " + p);
    const io::ImageHeader& spec = in.header();
    ImageInfo info;
    info.path = p;
    info.width = spec.width;
    info.height = spec.height;
    info.fileChannels = spec.channels;
    info.eightBit = spec.typeName == "uint8";
    const std::string space = lower(spec.attribute("oiio:ColorSpace"));
    info.taggedLinear = space == "linear" || space == "lin_srgb" || space == "scene_linear" || space == "lin_rec709";
    if (info.width <= 0 || info.height <= 0 || info.fileChannels <= 0)
        throw Error(where, "image " + p + " is empty (" + std::to_string(info.width) + "x" +
                               std::to_string(info.height) + ", " + std::to_string(info.fileChannels) + " channels)");
    // Refused before anything is decoded.
    if (double(info.width) * info.height > double(limits().imageTexels))
        throw Error(where, "image " + p + " is " + std::to_string(info.width) + "x" + std::to_string(info.height) +
                               ", larger than the limit of " + std::to_string(limits().imageTexels) +
                               " texels (--limit image-texels=N)");
    info.channels = info.fileChannels >= 3 ? 3 : 1;
    return info;
}

std::shared_ptr<CachedImage> openArrayImage(std::shared_ptr<const ArrayImage> array, const std::string& name,
                                            const std::string& encoding, const std::string& where,
                                            const std::string& encodingWhere) {
    ImageInfo info;
    info.path = "array \"" + name + "\"";
    info.width = array->width;
    info.height = array->height;
    info.fileChannels = array->channels;
    info.eightBit = array->eightBit;
    if (info.width <= 0 || info.height <= 0 || info.fileChannels <= 0 ||
        array->texels.size() != size_t(info.width) * size_t(info.height) * size_t(info.fileChannels))
        throw Error(where, "image " + info.path + " is empty or malformed (" + std::to_string(info.width) + "x" +
                               std::to_string(info.height) + ", " + std::to_string(info.fileChannels) + " channels)");
    if (double(info.width) * info.height > double(limits().imageTexels))
        throw Error(where, "image " + info.path + " is " + std::to_string(info.width) + "x" + std::to_string(info.height) +
                               ", larger than the limit of " + std::to_string(limits().imageTexels) +
                               " texels (--limit image-texels=N)");
    info.channels = info.fileChannels >= 3 ? 3 : 1;
    const Decoding d = parseDecoding(encoding, info.eightBit, false, encodingWhere);
    return std::make_shared<CachedImage>(info, d, std::move(array));
}

std::shared_ptr<CachedImage> openImage(const std::filesystem::path& path, const std::string& encoding,
                                       const std::string& where, const std::string& encodingWhere) {
    const ImageInfo info = readImageHeader(path, where);
    Decoding d = parseDecoding(encoding, info.eightBit, info.taggedLinear, encodingWhere);
    std::error_code ec;

    // Entries live as long as the process: a batch of variants reads each
    // image once. A file that changed since (its time or size; a tool or a
    // test in one process writing the image again) is read again.
    struct Entry {
        std::filesystem::file_time_type time;
        std::uintmax_t size = 0;
        std::shared_ptr<CachedImage> image;
    };
    static std::mutex mutex;
    static std::map<std::string, Entry> cache;
    const std::string key = std::filesystem::weakly_canonical(path, ec).string() + "|" + encoding;
    const auto time = std::filesystem::last_write_time(path, ec);
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    std::lock_guard<std::mutex> lock(mutex);
    Entry& e = cache[key];
    if (e.image && e.time == time && e.size == size) return e.image;
    auto img = std::make_shared<CachedImage>(info, d);
    e = Entry{time, size, img};
    return img;
}

}  // namespace texbake

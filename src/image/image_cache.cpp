#include "image/image_cache.h"

#include <algorithm>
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
                               didYouMean(e, std::vector<std::string>{"sRGB", "linear"}) +
                               " (choices: sRGB, linear, gamma <g>)");
    }
    return d;
}

namespace {

/// A file value as a linear value.
float decode(const Decoding& d, float v) {
    switch (d.kind) {
        case Decoding::SRGB: return srgbDecode(v);
        case Decoding::Gamma: return v > 0 ? std::pow(v, d.gamma) : v;
        case Decoding::Linear: break;
    }
    return v;
}

/// An image's size: refused if empty (or, for an array, its texels do not
/// match its size: `malformed`) or over the image-texels limit, before
/// anything is decoded.
void checkSize(const ImageInfo& info, long long maxTexels, bool malformed, const std::string& where) {
    if (info.width <= 0 || info.height <= 0 || info.fileChannels <= 0 || malformed)
        throw Error(where, "image " + info.path + (malformed ? " is empty or malformed (" : " is empty (") +
                               std::to_string(info.width) + "x" + std::to_string(info.height) + ", " +
                               std::to_string(info.fileChannels) + " channels)");
    if (double(info.width) * info.height > double(maxTexels))
        throw Error(where, "image " + info.path + " is " + std::to_string(info.width) + "x" +
                               std::to_string(info.height) + ", larger than the limit of " +
                               std::to_string(maxTexels) + " texels (" + option("limit", "image-texels=N") + ")");
}

/// Whether `choice` can be read from a file of `fileChannels`; throws Error
/// at `where` if not. Sets the texture's channel count.
void applyChoice(ImageInfo& info, ChannelChoice choice, const std::string& where) {
    info.channels = choice != ChannelChoice::Auto ? 1 : info.fileChannels >= 3 ? 3 : 1;
    if (choice == ChannelChoice::A && info.fileChannels != 2 && info.fileChannels < 4)
        throw Error(where, "image " + info.path + " has no alpha channel (" + std::to_string(info.fileChannels) +
                               (info.fileChannels == 1 ? " channel)" : " channels)"));
}

}  // namespace

const MipMap& CachedImage::mipmap(const std::string& where) const {
    std::call_once(once_, [this] {
        const std::string what = "cannot read image " + info_.path;
        try {
            const int nc = info_.fileChannels, w = info_.width, h = info_.height;
            // Auto: 1 channel: float; 2: grey + alpha, the grey; 3: RGB; 4+:
            // the first three. A choice reads the first four at most. Only
            // those are read (a file may have many more).
            const int out = info_.channels;
            const int in = choice_ == ChannelChoice::Auto ? out : std::min(nc, 4);
            std::vector<float> raw(size_t(w) * h * in);
            if (array_) {
                for (size_t i = 0; i < size_t(w) * h; ++i)
                    for (int c = 0; c < in; ++c) raw[i * in + c] = array_->texels[i * nc + c];
            } else {
                io::ImageReader reader(info_.path, "", what);
                if (reader.header().width != w || reader.header().height != h || reader.header().channels != nc)
                    throw Error("", "image " + info_.path + " changed while the graph was being baked");
                reader.read(in, DType::Float, raw.data());
            }
            for (float& v : raw)
                if (!std::isfinite(v)) v = 0;  // documented: non-finite texels read as 0
            std::vector<float> texels(size_t(w) * h * out);
            const bool grey = in < 3;
            ChannelChoice choice = choice_;
            if (choice == ChannelChoice::MeanOrAlpha) {
                bool allOne = true;
                for (size_t i = 0; in == 4 && allOne && i < size_t(w) * h; ++i) allOne = raw[i * 4 + 3] == 1;
                choice = in == 4 && !allOne ? ChannelChoice::A : ChannelChoice::Mean;
            }
            for (size_t i = 0; i < size_t(w) * h; ++i) {
                const float* t = &raw[i * in];
                float* o = &texels[i * out];
                switch (choice) {
                    case ChannelChoice::MeanOrAlpha:  // resolved above
                    case ChannelChoice::Auto:
                        for (int c = 0; c < out; ++c) o[c] = decode(decoding_, t[c]);
                        break;
                    case ChannelChoice::R: o[0] = decode(decoding_, t[0]); break;
                    case ChannelChoice::G: o[0] = decode(decoding_, t[grey ? 0 : 1]); break;
                    case ChannelChoice::B: o[0] = decode(decoding_, t[grey ? 0 : 2]); break;
                    case ChannelChoice::A: o[0] = t[in - 1]; break;  // 2 channels: the second; 4: the fourth
                    case ChannelChoice::Mean:
                        o[0] = grey ? decode(decoding_, t[0])
                                    : (decode(decoding_, t[0]) + decode(decoding_, t[1]) + decode(decoding_, t[2])) / 3;
                        break;
                    case ChannelChoice::Luminance:
                        o[0] = decode(decoding_, grey ? t[0] : 0.212671f * t[0] + 0.715160f * t[1] + 0.072169f * t[2]);
                        break;
                }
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

ImageInfo readImageHeader(const std::filesystem::path& path, long long maxTexels, const std::string& where) {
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
    checkSize(info, maxTexels, false, where);
    info.channels = info.fileChannels >= 3 ? 3 : 1;
    return info;
}

std::shared_ptr<CachedImage> openArrayImage(std::shared_ptr<const ArrayImage> array, long long maxTexels,
                                            const std::string& name, const std::string& encoding, const std::string& where,
                                            const std::string& encodingWhere, ChannelChoice choice,
                                            const std::string& choiceWhere) {
    ImageInfo info;
    info.path = "array \"" + name + "\"";
    info.width = array->width;
    info.height = array->height;
    info.fileChannels = array->channels;
    info.eightBit = array->eightBit;
    checkSize(info, maxTexels, array->texels.size() != size_t(std::max(0, info.width)) * size_t(std::max(0, info.height)) *
                                                size_t(std::max(0, info.fileChannels)),
              where);
    applyChoice(info, choice, choiceWhere);
    const Decoding d = parseDecoding(encoding, info.eightBit, false, encodingWhere);
    return std::make_shared<CachedImage>(info, d, choice, std::move(array));
}

std::shared_ptr<CachedImage> openImage(const std::filesystem::path& path, long long maxTexels, const std::string& encoding,
                                       const std::string& where, const std::string& encodingWhere,
                                       ChannelChoice choice, const std::string& choiceWhere) {
    ImageInfo info = readImageHeader(path, maxTexels, where);
    applyChoice(info, choice, choiceWhere);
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
    const std::string key =
        std::filesystem::weakly_canonical(path, ec).string() + "|" + encoding + "|" + std::to_string(int(choice));
    const auto time = std::filesystem::last_write_time(path, ec);
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    std::lock_guard<std::mutex> lock(mutex);
    Entry& e = cache[key];
    if (e.image && e.time == time && e.size == size) return e.image;
    auto img = std::make_shared<CachedImage>(info, d, choice);
    e = Entry{time, size, img};
    return img;
}

}  // namespace texbake

#include "io/exr.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStdIO.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfTileDescription.h>
#include <OpenEXR/ImfVersion.h>
#include <Imath/half.h>

#include <algorithm>
#include <cstring>
#include <vector>

#include "texbake/error.h"
#include "io/write.h"

namespace texbake::io {

namespace {

/// OpenImageIO's order of the channels it hands on: by layer (the name up to
/// its last dot), then the reserved names in this order (any case), then
/// by name.
int specialIndex(const std::string& suffix) {
    static const char* const kSpecial[] = {"R",  "Red", "G",  "Green", "B",  "Blue", "Y",     "real",  "imag", "A",
                                           "Alpha", "AR", "RA", "AG",    "GA", "AB",   "BA", "Z", "Depth", "Zback"};
    for (int i = 0; i < int(sizeof kSpecial / sizeof *kSpecial); ++i)
        if (strcasecmp(suffix.c_str(), kSpecial[i]) == 0) return i;
    return 10000;
}

struct Channel {
    std::string name, layer, suffix;
    Imf::PixelType type;
    int special;
};

const char* typeName(Imf::PixelType t) { return t == Imf::HALF ? "half" : t == Imf::FLOAT ? "float" : "uint"; }

}  // namespace

struct ExrFile::Impl {
    std::unique_ptr<Imf::InputFile> in;  // opened by the first read
    std::vector<Channel> channels;       // in OpenImageIO's order
    Imath::Box2i window;
};

bool isExr(const unsigned char* head, size_t size) {
    return size >= 4 && head[0] == 0x76 && head[1] == 0x2f && head[2] == 0x31 && head[3] == 0x01;
}

bool exrWritesNatively(const BakedImage& img, const WriteOptions& options) {
    return !options.mipmap && (img.dtype == DType::Half || img.dtype == DType::Float) && img.width > 0 && img.height > 0;
}

void writeExr(const std::filesystem::path& file, const BakedImage& img, const Metadata& metadata,
              const std::string& label) {
    std::vector<std::string> names = img.channelNames;
    if (names.empty()) names = img.channels == 3 ? std::vector<std::string>{"R", "G", "B"} : std::vector<std::string>{"Y"};
    if (int(names.size()) != img.channels) throw Error(label, "internal: channel names do not match the channels");
    try {
        // Imf::Header's defaults are the windows, aspect, screen window, line
        // order and ZIP that OpenImageIO wrote.
        Imf::Header header(img.width, img.height);
        header.compression() = Imf::ZIP_COMPRESSION;
        for (const auto& [k, v] : metadata) header.insert(k, Imf::StringAttribute(v));
        header.insert("capDate", Imf::StringAttribute(sourceDateText()));  // as OpenImageIO wrote it, "" without a date
        const bool mixed = !img.channelTypes.empty();
        const size_t bpv = mixed ? 4 : img.bytesPerValue();
        const Imf::PixelType memory = mixed || img.dtype == DType::Float ? Imf::FLOAT : Imf::HALF;
        Imf::FrameBuffer fb;
        char* base = reinterpret_cast<char*>(const_cast<uint8_t*>(img.bytes.data()));
        const size_t pixels = size_t(img.width) * size_t(img.height);
        std::vector<std::vector<Imath::half>> halves;  // mixed layers' half channels, converted
        halves.reserve(size_t(img.channels));
        for (int c = 0; c < img.channels; ++c) {
            const DType d = mixed ? img.channelTypes[size_t(c)] : img.dtype;
            header.channels().insert(names[size_t(c)], Imf::Channel(d == DType::Half ? Imf::HALF : Imf::FLOAT));
            if (mixed && d == DType::Half) {
                // The floats are already rounded to half: exact.
                halves.emplace_back(pixels);
                for (size_t p = 0; p < pixels; ++p) {
                    float v;
                    std::memcpy(&v, base + (p * size_t(img.channels) + size_t(c)) * 4, 4);
                    halves.back()[p] = Imath::half(v);
                }
                fb.insert(names[size_t(c)], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(halves.back().data()), 2,
                                                       2 * size_t(img.width)));
                continue;
            }
            fb.insert(names[size_t(c)], Imf::Slice(memory, base + size_t(c) * bpv, bpv * size_t(img.channels),
                                                   bpv * size_t(img.channels) * size_t(img.width)));
        }
        Imf::OutputFile out(file.string().c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(img.height);
    } catch (const std::exception& e) {
        throw Error(label, "write failed: " + oneLine(e.what()));
    }
}

ExrFile::ExrFile(const std::string& path, const std::string& where, const std::string& what)
    : path_(path), where_(where), what_(what) {
    try {
        // Only the header here, read with OpenEXR's own parser and checked
        // as InputFile checks it: InputFile would also read (and first
        // allocate) the table of every block's offset, as large as the
        // header's height says, before the caller has compared that
        // height with its limits. The version field first: multi-part and
        // deep files are the image library's.
        Imf::StdIFStream stream(path.c_str());
        char head[8] = {};
        stream.read(head, 8);
        const int version = int(uint8_t(head[4])) | int(uint8_t(head[5])) << 8 | int(uint8_t(head[6])) << 16 |
                            int(uint8_t(head[7])) << 24;
        if (Imf::isMultiPart(version) || Imf::isNonImage(version) || !Imf::supportsFlags(Imf::getFlags(version)))
            return;
        Imf::Header h;
        int v = version;
        h.readFrom(stream, v);
        h.sanityCheck(Imf::isTiled(version));
        auto impl = std::make_unique<Impl>();
        for (auto i = h.channels().begin(); i != h.channels().end(); ++i) {
            const Imf::Channel& ch = i.channel();
            if (ch.type == Imf::UINT || ch.xSampling != 1 || ch.ySampling != 1) return;
            Channel c{i.name(), "", i.name(), ch.type, 0};
            const size_t dot = c.name.find_last_of('.');
            if (dot != std::string::npos) {
                c.layer = c.name.substr(0, dot + 1);
                c.suffix = c.name.substr(dot + 1);
            }
            c.special = specialIndex(c.suffix);
            impl->channels.push_back(c);
        }
        if (impl->channels.empty()) return;
        std::stable_sort(impl->channels.begin(), impl->channels.end(), [](const Channel& a, const Channel& b) {
            if (a.layer != b.layer) return a.layer < b.layer;
            if (a.special != b.special) return a.special < b.special;
            return a.suffix < b.suffix;
        });
        if (h.hasTileDescription()) {
            const Imf::TileDescription& td = h.tileDescription();
            if (td.mode == Imf::RIPMAP_LEVELS) return;
            header_.tileWidth = int(td.xSize);
            header_.tileHeight = int(td.ySize);
        }
        impl->window = h.dataWindow();
        const long long w = (long long)impl->window.max.x - impl->window.min.x + 1,
                        hh = (long long)impl->window.max.y - impl->window.min.y + 1;
        if (w <= 0 || hh <= 0 || w > (1 << 30) || hh > (1 << 30)) return;  // the library's to refuse
        header_.width = int(w);
        header_.height = int(hh);
        header_.channels = int(impl->channels.size());
        bool same = true;
        bool anyFloat = false;
        for (const Channel& c : impl->channels) {
            header_.channelNames.push_back(c.name);
            header_.channelTypeNames.push_back(typeName(c.type));
            same = same && c.type == impl->channels.front().type;
            anyFloat = anyFloat || c.type == Imf::FLOAT;
        }
        header_.typeName = anyFloat ? "float" : "half";
        header_.dtype = anyFloat ? DType::Float : DType::Half;
        if (!same)
            for (const Channel& c : impl->channels)
                header_.channelTypes.push_back(c.type == Imf::HALF ? DType::Half : DType::Float);
        if (h.hasTileDescription() && h.tileDescription().mode == Imf::MIPMAP_LEVELS) {
            // OpenEXR's level count: log2 of the larger side, rounded as the
            // file says, plus one.
            long long side = std::max(w, hh);
            levels_ = 1;
            const bool up = h.tileDescription().roundingMode == Imf::ROUND_UP;
            while (side > 1) {
                side = up ? (side + 1) / 2 : side / 2;
                ++levels_;
            }
        }
        for (auto i = h.begin(); i != h.end(); ++i)
            if (auto* s = dynamic_cast<const Imf::StringAttribute*>(&i.attribute()))
                header_.attributes.emplace_back(i.name(), s->value());
        header_.attributes.emplace_back("oiio:ColorSpace", "Linear");
        impl_ = std::move(impl);
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw Error(where, what + ": " + oneLine(e.what()));
    }
}

ExrFile::~ExrFile() = default;

void ExrFile::read(int channels, DType type, void* data) {
    if (!impl_) throw Error(where_, what_ + ": internal: the file is not open");
    try {
        if (!impl_->in) impl_->in = std::make_unique<Imf::InputFile>(path_.c_str());
        if (impl_->in->header().dataWindow() != impl_->window)
            throw Error(where_, what_ + ": the file changed while it was read");
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw Error(where_, what_ + ": " + oneLine(e.what()));
    }
    channels = std::min(channels, header_.channels);
    const size_t bpv = type == DType::Half ? 2 : 4;
    if (type != DType::Half && type != DType::Float) throw Error(where_, what_ + ": internal: an OpenEXR read as integers");
    const Imf::PixelType memory = type == DType::Half ? Imf::HALF : Imf::FLOAT;
    const size_t xs = bpv * size_t(channels), ys = xs * size_t(header_.width);
    // OpenEXR addresses the buffer by the data window's coordinates.
    char* origin = static_cast<char*>(data) - (long long)impl_->window.min.x * (long long)xs -
                   (long long)impl_->window.min.y * (long long)ys;
    try {
        Imf::FrameBuffer fb;
        for (int c = 0; c < channels; ++c)
            fb.insert(impl_->channels[size_t(c)].name, Imf::Slice(memory, origin + size_t(c) * bpv, xs, ys));
        impl_->in->setFrameBuffer(fb);
        impl_->in->readPixels(impl_->window.min.y, impl_->window.max.y);
    } catch (const std::exception& e) {
        throw Error(where_, what_ + ": " + oneLine(e.what()));
    }
}

}  // namespace texbake::io

// Writing one image file through OpenImageIO: the format from texbake's own
// table (io/formats.h), every option the table allows applied.

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <ctime>

#include "texbake/error.h"
#include "io/formats.h"
#include "io/oiio_types.h"
#include "io/read.h"
#include "io/write.h"
#include "io/image_library.h"
#include "io/provenance_text.h"

namespace texbake::io {

namespace {

/// A tiled, MIP-mapped texture laid out as maketx writes one: 64×64 tiles,
/// every level down to 1×1 (each side halved, rounded down, as maketx and
/// OpenEXR do), each level the box-filtered previous one (computed in float
/// from the stored values, as maketx does), and maketx's header fields
/// (textureformat, wrapmodes, fovcot), so texture systems read it as is.
/// Written here rather than through ImageBufAlgo::make_texture because
/// Debian 12's OpenImageIO fills the unused part of a level's edge tiles
/// with whatever was in memory (maketx's own files differ from run to run):
/// here every tile is written whole, its unused part zero, so the same graph
/// gives the same bytes.
void writeTexture(const std::filesystem::path& file, const BakedImage& img, const std::string& wrap,
                  OIIO::ImageSpec spec, const ImageFormat& fmt, const std::string& label) {
    auto out = OIIO::ImageOutput::create(fmt.oiioName);
    // OpenEXR holds MIP levels; TIFF holds them as subimages, as maketx writes them.
    if (!out || !out->supports("tiles") || !(out->supports("mipmap") || out->supports("multiimage")))
        throw Error(label, std::string(fmt.name) + " files cannot be written tiled and MIP-mapped here");
    const auto append = out->supports("mipmap") ? OIIO::ImageOutput::AppendMIPLevel : OIIO::ImageOutput::AppendSubimage;
    constexpr int kTile = 64;
    spec.tile_width = spec.tile_height = kTile;
    spec.tile_depth = 1;
    spec.attribute("textureformat", "Plain Texture");
    spec.attribute("wrapmodes", wrap + "," + wrap);
    spec.attribute("fovcot", float(img.width) / float(img.height));
    if (*fmt.fileCompression == 0) spec.attribute("compression", "zip");  // maketx's default
    spec.attribute("planarconfig", "contig");
    const int nc = img.channels;
    // Level 0 in float, decoded from the stored values (integers to [0, 1],
    // no colour conversion); OpenImageIO converts each level back exactly.
    std::vector<float> level(size_t(img.width) * img.height * nc);
    for (size_t k = 0; k < level.size(); ++k) level[k] = img.valueAsFloat(k);
    int w = img.width, h = img.height;
    std::vector<float> tile(size_t(kTile) * kTile * nc);
    std::vector<uint8_t> codes8(tile.size());
    std::vector<uint16_t> codes16(tile.size());
    for (int lvl = 0;; ++lvl) {
        OIIO::ImageSpec ls = spec;
        ls.width = ls.full_width = w;
        ls.height = ls.full_height = h;
        const bool ok = lvl == 0 ? out->open(file.string(), ls, OIIO::ImageOutput::Create)
                                 : out->open(file.string(), ls, append);
        if (!ok) throw Error(label, "cannot open for writing: " + oneLine(out->geterror()));
        for (int ty = 0; ty < h; ty += kTile)
            for (int tx = 0; tx < w; tx += kTile) {
                std::fill(tile.begin(), tile.end(), 0.0f);
                for (int y = ty; y < std::min(h, ty + kTile); ++y)
                    std::memcpy(&tile[(size_t(y - ty) * kTile) * nc], &level[(size_t(y) * w + tx) * nc],
                                sizeof(float) * nc * size_t(std::min(kTile, w - tx)));
                // Integers converted here, as OpenImageIO converts them on
                // x86-64 (v·max + 0.5, clamped, truncated: two roundings),
                // since Debian's aarch64 OpenImageIO fuses that into one
                // (GCC's -ffp-contract=fast) and rounds some ties the other way.
                const void* data = tile.data();
                OIIO::TypeDesc type = OIIO::TypeDesc::FLOAT;
                if (spec.format == OIIO::TypeDesc::UINT8 || spec.format == OIIO::TypeDesc::UINT16) {
                    const bool u8 = spec.format == OIIO::TypeDesc::UINT8;
                    const float top = u8 ? 255.0f : 65535.0f;
                    for (size_t k = 0; k < tile.size(); ++k) {
                        float s = tile[k] * top;
                        s += 0.5f;
                        s = s < 0 ? 0 : s > top ? top : s;
                        if (u8)
                            codes8[k] = uint8_t(s);
                        else
                            codes16[k] = uint16_t(s);
                    }
                    data = u8 ? static_cast<const void*>(codes8.data()) : codes16.data();
                    type = spec.format;
                }
                if (!out->write_tile(tx, ty, 0, type, data)) {
                    std::string e = oneLine(out->geterror());
                    out->close();
                    throw Error(label, "write failed: " + e);
                }
            }
        if (w == 1 && h == 1) break;
        // The next level: each texel the mean of the 2×2 (or, along a side
        // of odd length, 3-wide) box of the level above that it covers.
        const int nw = std::max(1, w / 2), nh = std::max(1, h / 2);
        std::vector<float> next(size_t(nw) * nh * nc);
        for (int y = 0; y < nh; ++y)
            for (int x = 0; x < nw; ++x)
                for (int c = 0; c < nc; ++c) {
                    // The box [x·w/nw, (x+1)·w/nw) of the level above, with
                    // fractional weights at its ends.
                    const double x0 = double(x) * w / nw, x1 = double(x + 1) * w / nw;
                    const double y0 = double(y) * h / nh, y1 = double(y + 1) * h / nh;
                    double sum = 0;
                    for (int sy = int(y0); sy < int(std::ceil(y1)) && sy < h; ++sy) {
                        const double wy = std::min<double>(sy + 1, y1) - std::max<double>(sy, y0);
                        for (int sx = int(x0); sx < int(std::ceil(x1)) && sx < w; ++sx) {
                            const double wx = std::min<double>(sx + 1, x1) - std::max<double>(sx, x0);
                            sum += wx * wy * level[(size_t(sy) * w + sx) * nc + c];
                        }
                    }
                    next[(size_t(y) * nw + x) * nc + c] = float(sum / ((x1 - x0) * (y1 - y0)));
                }
        level.swap(next);
        w = nw;
        h = nh;
    }
    if (!out->close()) throw Error(label, "write failed: " + oneLine(out->geterror()));
}

}  // namespace

void oiioWrite(const std::filesystem::path& file, const BakedImage& img, const WriteOptions& options,
               const Metadata& metadata, const std::string& label) {
    // The format comes from the table (extensions case-insensitive), not
    // from OpenImageIO's reading of the name, so every option below applies.
    const ImageFormat* fmt = formatForPath(file);
    if (!fmt) throw Error(label, "unknown image format (use " + extensionList() + ")");
    auto out = OIIO::ImageOutput::create(fmt->oiioName);
    if (!out) throw Error(label, "cannot write this format: " + oneLine(OIIO::geterror()));
    if (fmt->rgbOnly && img.channels == 1) {
        // Grey → RGB for a three-channel-only format (HDR).
        BakedImage rgb = img;
        rgb.channels = 3;
        const size_t bpv = img.bytesPerValue(), n = size_t(img.width) * img.height;
        rgb.bytes.resize(n * 3 * bpv);
        for (size_t i = 0; i < n; ++i)
            for (int c = 0; c < 3; ++c) std::memcpy(&rgb.bytes[(i * 3 + c) * bpv], &img.bytes[i * bpv], bpv);
        oiioWrite(file, rgb, options, metadata, label);
        return;
    }
    OIIO::ImageSpec spec(img.width, img.height, img.channels, oiioType(img.dtype));
    if (!img.channelNames.empty()) spec.channelnames = img.channelNames;
    else if (img.channels == 3) spec.channelnames = {"R", "G", "B"};
    else spec.channelnames = {"Y"};
    spec.alpha_channel = -1;
    for (int c = 0; c < img.channels; ++c)
        if (spec.channelnames[size_t(c)] == "A") spec.alpha_channel = c;
    // Packed channels are data: the alpha channel is not a coverage the
    // others were multiplied by, so the writer must not divide by it.
    if (spec.alpha_channel >= 0) spec.attribute("oiio:UnassociatedAlpha", 1);
    if (!img.channelTypes.empty()) {
        // Half and float layers in one EXR: each channel stored in its own
        // type (the values given as float are already rounded to it).
        spec.channelformats.clear();
        for (DType d : img.channelTypes) spec.channelformats.push_back(oiioType(d));
        spec.format = OIIO::TypeDesc::FLOAT;
    }
    for (auto& [k, v] : metadata) spec.attribute(k, v);
    // TIFF (.tx), JPEG and HDR keep no arbitrary attributes: the provenance
    // goes into the one text field each keeps (ImageDescription: a TIFF tag,
    // JPEG's comment, a Radiance header line), as a marked JSON object that
    // the reader unpacks (oiio_read.cpp), so `texbake info` finds it there too.
    {
        std::string j = "{";
        for (auto& [k, v] : metadata)
            if (k.rfind("texbake:", 0) == 0) j += std::string(j.size() > 1 ? "," : "") + jsonString(k) + ":" + jsonString(v);
        const std::string name = fmt->name;  // PNG and EXR keep the attributes themselves
        if (j.size() > 1 && (name == "TIFF" || name == "TX" || name == "JPEG"))
            spec.attribute("ImageDescription", std::string(kProvenanceMark) + j + "}");
    }
    // OpenImageIO writes PNG's sRGB chunk for "sRGB" and gAMA 1.0 for "Linear".
    if (!options.colorSpace.empty()) spec.attribute("oiio:ColorSpace", options.colorSpace);
    spec.attribute("DateTime", sourceDateText());  // OpenImageIO omits an empty DateTime
    if (fmt->compressionLevel)
        spec.attribute("png:compressionLevel", options.compression >= 0 ? options.compression : kDefaultPngLevel);
    if (*fmt->fileCompression) spec.attribute("compression", fmt->fileCompression);
    if (options.mipmap) {
        writeTexture(file, img, options.wrap, spec, *fmt, label);
        return;
    }
    if (!out->open(file.string(), spec)) throw Error(label, "cannot open for writing: " + oneLine(out->geterror()));
    if (!out->write_image(oiioType(img.dtype), img.bytes.data())) {
        std::string e = oneLine(out->geterror());
        out->close();
        throw Error(label, "write failed: " + e);
    }
    if (!out->close()) throw Error(label, "write failed: " + oneLine(out->geterror()));
    // Radiance HDR: OpenImageIO's writer keeps no description, but the
    // format's header takes VARIABLE=value lines (readers skip those they do
    // not know): the provenance goes in as one, after the magic line.
    if (std::string(fmt->oiioName) == "hdr") {
        std::string j = "{";
        for (auto& [k, v] : metadata)
            if (k.rfind("texbake:", 0) == 0) j += std::string(j.size() > 1 ? "," : "") + jsonString(k) + ":" + jsonString(v);
        if (j.size() > 1) {
            std::ifstream in(file, std::ios::binary);
            std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
            in.close();
            const size_t nl = bytes.find('\n');
            if (nl != std::string::npos) {
                bytes.insert(nl + 1, std::string(kHdrProvenanceVariable) + "=" + j + "}\n");
                std::ofstream o(file, std::ios::binary | std::ios::trunc);
                o.write(bytes.data(), std::streamsize(bytes.size()));
                if (!o) throw Error(label, "write failed: cannot add the provenance line");
            }
        }
    }
}

}  // namespace texbake::io

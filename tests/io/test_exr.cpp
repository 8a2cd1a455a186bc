// texbake's own OpenEXR reading and writing (src/io/exr.cpp) against
// OpenImageIO's, which texbake used before and still uses for MIP-mapped
// writes and unusual files: the independent reference. The writer must give
// the same bytes, the reader the same header (OpenImageIO's channel order
// and type names) and bit for bit the same values.

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenImageIO/imageio.h>

#include <cstdlib>
#include <cstring>

#include "doctest/doctest.h"
#include "helpers.h"
#include "io/exr.h"
#include "io/image_library.h"
#include "io/oiio_types.h"
#include "io/read.h"
#include "texbake/bake.h"

namespace fs = std::filesystem;
using namespace texbake;

namespace {

/// Random finite values of each channel's type (half values as half bits,
/// or, for mixed channels, floats already rounded to their channel's type).
BakedImage randomExr(int w, int h, std::vector<std::string> names, DType dtype, std::vector<DType> types,
                     uint32_t seed) {
    BakedImage img;
    img.width = w;
    img.height = h;
    img.channels = int(names.size());
    img.dtype = dtype;
    img.channelNames = std::move(names);
    img.channelTypes = std::move(types);
    const size_t n = size_t(w) * h * img.channels;
    img.bytes.resize(n * img.bytesPerValue());
    for (size_t i = 0; i < n; ++i) {
        seed = seed * 1664525u + 1013904223u;
        const float v = float(int(seed >> 9) - (1 << 22)) / float(1 << 20);  // in [-4, 4)
        const DType t = img.channelTypes.empty() ? dtype : img.channelTypes[i % size_t(img.channels)];
        const Imath::half hv(v);
        if (dtype == DType::Half) std::memcpy(&img.bytes[2 * i], &hv, 2);
        else {
            const float f = t == DType::Half ? float(hv) : v;
            std::memcpy(&img.bytes[4 * i], &f, 4);
        }
    }
    return img;
}

OIIO::ImageSpec oiioSpec(const std::string& path, std::unique_ptr<OIIO::ImageInput>& in) {
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    in = OIIO::ImageInput::open(path, &config);
    REQUIRE(in);
    return in->spec();
}

void compareReaders(const fs::path& f) {
    CAPTURE(f.string());
    std::unique_ptr<OIIO::ImageInput> in;
    const OIIO::ImageSpec s = oiioSpec(f.string(), in);
    io::ImageReader mine(f.string(), f.string(), "cannot read image");
    const io::ImageHeader& h = mine.header();
    CHECK(h.width == s.width);
    CHECK(h.height == s.height);
    CHECK(h.channels == s.nchannels);
    CHECK(h.typeName == std::string(s.format.c_str()));
    CHECK(h.channelNames == s.channelnames);
    std::vector<DType> types;
    for (const auto& t : s.channelformats) types.push_back(io::dtypeOf(t));
    CHECK(h.channelTypes == types);
    for (int c = 0; c < s.nchannels; ++c) CHECK(h.channelTypeNames[size_t(c)] == std::string(s.channelformat(c).c_str()));
    CHECK(h.tileWidth == s.tile_width);
    CHECK(h.tileHeight == s.tile_height);
    for (const char* key : {"oiio:ColorSpace", "texbake:node", "Software"})
        CHECK(h.attribute(key) == s.get_string_attribute(key));
    const size_t n = size_t(s.width) * s.height * s.nchannels;
    std::vector<float> a(n), b(n);
    mine.read(h.channels, DType::Float, a.data());
    REQUIRE(in->read_image(0, 0, 0, s.nchannels, OIIO::TypeDesc::FLOAT, b.data()));
    CHECK(std::memcmp(a.data(), b.data(), n * 4) == 0);
    if (h.channelTypes.empty() && h.dtype == DType::Half) {  // as stitch reads a half file
        std::vector<uint16_t> ha(n), hb(n);
        io::ImageReader again(f.string(), f.string(), "cannot read image");
        again.read(h.channels, DType::Half, ha.data());
        REQUIRE(in->read_image(0, 0, 0, s.nchannels, OIIO::TypeDesc::HALF, hb.data()));
        CHECK(ha == hb);
    }
    int levels = 1;
    if (s.tile_width > 0) {
        while (in->seek_subimage(0, levels)) ++levels;
    }
    CHECK(mine.mipLevels() == levels);
}

}  // namespace

TEST_CASE("OpenEXR writer: the same bytes as OpenImageIO's for half, float and mixed layers, with metadata and dates") {
    const fs::path dir = testing::scratchDir("exr_writer");
    using D = DType;
    struct Case {
        std::vector<std::string> names;
        DType dtype;
        std::vector<DType> types;
    };
    const std::vector<Case> cases = {
        {{"Y"}, D::Half, {}},
        {{"R", "G", "B"}, D::Float, {}},
        {{"R", "G", "B", "A"}, D::Half, {}},
        {{"height", "mask"}, D::Float, {}},
        {{"albedo.R", "albedo.G", "albedo.B", "height", "normal.X", "normal.Y", "normal.Z"}, D::Float,
         {D::Half, D::Half, D::Half, D::Float, D::Half, D::Half, D::Half}},
    };
    const Metadata md = {{"Software", "texbake test"}, {"texbake:graph_sha1", "ABC"}, {"texbake:node", "n"}};
    int compared = 0;
    for (size_t k = 0; k < cases.size(); ++k)
        for (const auto& size : {std::pair<int, int>{1, 1}, {37, 19}, {64, 40}}) {
            const int w = size.first, h = size.second;
            const BakedImage img = randomExr(w, h, cases[k].names, cases[k].dtype, cases[k].types, uint32_t(k * 7 + w));
            CAPTURE(k);
            CAPTURE(w);
            compared += testing::sameBytesWithAndWithoutDate(
                dir, ".exr", [&](const fs::path& f) { io::writeExr(f, img, md, "native"); },
                [&](const fs::path& f) { io::openImageIO().write(f, img, WriteOptions{}, md, "oiio"); });
        }
    MESSAGE(compared << " OpenEXR files compared byte for byte");
}

TEST_CASE("OpenEXR reader: OpenImageIO's header, channel order and values, bit for bit") {
    const fs::path dir = testing::scratchDir("exr_reader");
    using D = DType;
    std::vector<fs::path> files;
    int n = 0;
    auto add = [&](const BakedImage& img, bool native, const WriteOptions& opt = {}) {
        const fs::path f = dir / ("e" + std::to_string(n++) + ".exr");
        if (native) io::writeExr(f, img, {{"texbake:node", "x"}, {"Software", "s"}}, "test");
        else io::openImageIO().write(f, img, opt, {{"texbake:node", "x"}}, "test");
        files.push_back(f);
    };
    add(randomExr(21, 13, {"Y"}, D::Half, {}, 1), true);
    add(randomExr(21, 13, {"R", "G", "B"}, D::Float, {}, 2), true);
    // Names in an order OpenImageIO re-sorts: layers, reserved names, case.
    add(randomExr(9, 7, {"Z", "alpha", "B", "g", "R", "foo", "bar.R", "bar.A", "bar.aa", "Y"}, D::Half, {}, 3), true);
    add(randomExr(9, 7, {"albedo.R", "albedo.G", "albedo.B", "height", "normal.X"}, D::Float,
                  {D::Half, D::Half, D::Half, D::Float, D::Half}, 4),
        true);
    // Tiled and MIP-mapped (OpenImageIO's writer, as for "mipmap": true).
    BakedImage mip = randomExr(40, 24, {"R", "G", "B"}, D::Half, {}, 5);
    WriteOptions tiled;
    tiled.mipmap = true;
    tiled.wrap = "periodic";
    add(mip, false, tiled);
    // A data window that does not start at 0, written with OpenEXR itself.
    {
        const fs::path f = dir / "window.exr";
        Imf::Header header(Imath::Box2i({0, 0}, {15, 15}), Imath::Box2i({3, 5}, {12, 9}));
        header.channels().insert("Y", Imf::Channel(Imf::FLOAT));
        std::vector<float> px(10 * 5);
        for (size_t i = 0; i < px.size(); ++i) px[i] = float(i) * 0.25f;
        Imf::FrameBuffer fb;
        fb.insert("Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(px.data()) - (3 + 5 * 10) * 4, 4, 40));
        Imf::OutputFile out(f.c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(5);
        files.push_back(f);
    }
    for (const fs::path& f : files) compareReaders(f);
    MESSAGE(files.size() << " OpenEXR files read both ways");
}

TEST_CASE("OpenEXR reader: uint channels go to the image library, which reads them as OpenImageIO does") {
    const fs::path dir = testing::scratchDir("exr_uint");
    const fs::path f = dir / "ids.exr";
    Imf::Header header(4, 3);
    header.channels().insert("id", Imf::Channel(Imf::UINT));
    std::vector<uint32_t> px(12);
    for (size_t i = 0; i < px.size(); ++i) px[i] = uint32_t(i * 1000003u);
    Imf::FrameBuffer fb;
    fb.insert("id", Imf::Slice(Imf::UINT, reinterpret_cast<char*>(px.data()), 4, 16));
    {
        Imf::OutputFile out(f.c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(3);
    }
    io::ExrFile native(f.string(), "w", "cannot read image");
    CHECK_FALSE(native.handles());
    compareReaders(f);
}

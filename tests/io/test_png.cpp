// texbake's own PNG reading and writing (src/io/png.cpp) against
// OpenImageIO's, which texbake used for PNG before and still uses for the
// other formats: the independent reference. The writer must give the same
// bytes (so files, and every CI diff of them, are what they were); the
// reader the same header and, bit for bit, the same values, including for
// the PNG kinds texbake never writes (palettes, 1-bit grey, tRNS,
// interlacing), made here with libpng directly.

#include <OpenImageIO/imageio.h>
#include <png.h>
#include <zlib.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "doctest/doctest.h"
#include "helpers.h"
#include "io/image_library.h"
#include "io/oiio_types.h"
#include "io/png.h"
#include "io/read.h"
#include "texbake/bake.h"
#include "texbake/error.h"

namespace fs = std::filesystem;
using namespace texbake;

namespace {

BakedImage randomImage(int w, int h, int channels, DType dtype, uint32_t seed) {
    BakedImage img;
    img.width = w;
    img.height = h;
    img.channels = channels;
    img.dtype = dtype;
    img.bytes.resize(size_t(w) * h * channels * img.bytesPerValue());
    // Smooth ramps with noise in the low bits, so the filters and zlib have
    // something to choose between.
    for (size_t i = 0; i < img.bytes.size(); ++i) {
        seed = seed * 1664525u + 1013904223u;
        img.bytes[i] = uint8_t((i / 7 % 256) ^ ((seed >> 28) & 3));
    }
    return img;
}

std::vector<float> readFloatWith(const std::string& path, bool oiio) {
    if (oiio) {
        OIIO::ImageSpec config;  // as texbake reads: a fourth channel is data, not premultiplied
        config.attribute("oiio:UnassociatedAlpha", 1);
        auto in = OIIO::ImageInput::open(path, &config);
        REQUIRE(in);
        const auto& s = in->spec();
        std::vector<float> v(size_t(s.width) * s.height * s.nchannels);
        REQUIRE(in->read_image(0, 0, 0, s.nchannels, OIIO::TypeDesc::FLOAT, v.data()));
        return v;
    }
    io::ImageReader in(path, path, "cannot read image");
    const auto& h = in.header();
    std::vector<float> v(size_t(h.width) * h.height * h.channels);
    in.read(h.channels, DType::Float, v.data());
    return v;
}

/// A PNG of the given libpng colour type and depth (palette: 4 entries; a
/// tRNS entry when `trns`), written with libpng itself.
void writeWithLibpng(const fs::path& file, int w, int h, int colour, int depth, bool trns, bool interlace) {
    std::FILE* f = std::fopen(file.c_str(), "wb");
    REQUIRE(f);
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(png);
    png_init_io(png, f);
    png_set_IHDR(png, info, w, h, depth, colour, interlace ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (colour == PNG_COLOR_TYPE_PALETTE) {
        png_color pal[256];
        png_byte alpha[256];
        const int entries = 1 << depth;
        for (int i = 0; i < entries; ++i) {
            pal[i] = {png_byte(i * 7), png_byte(255 - i), png_byte(i * 13 % 256)};
            alpha[i] = png_byte(i * 5 % 256);
        }
        png_set_PLTE(png, info, pal, entries);
        if (trns) png_set_tRNS(png, info, alpha, entries, nullptr);
    } else if (trns && colour == PNG_COLOR_TYPE_GRAY) {
        png_color_16 key{};
        key.gray = 1;
        png_set_tRNS(png, info, nullptr, 0, &key);
    }
    png_write_info(png, info);
    const int passes = interlace ? png_set_interlace_handling(png) : 1;
    const size_t rowBytes = png_get_rowbytes(png, info);
    std::vector<png_byte> row(rowBytes);
    for (int pass = 0; pass < passes; ++pass)
        for (int y = 0; y < h; ++y) {
            for (size_t i = 0; i < rowBytes; ++i) row[i] = png_byte((i * 29 + size_t(y) * 71) % 256);
            png_write_row(png, row.data());
        }
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
}

}  // namespace

TEST_CASE("PNG writer: the same bytes as OpenImageIO's for every dtype, channel count, colour space, level and metadata") {
    const fs::path dir = testing::scratchDir("png_writer");
    const Metadata md = {{"Software", "texbake test"}, {"texbake:graph_sha1", "ABC"}, {"texbake:overrides", "[\"a=1\"]"}};
    int compared = 0;
    for (DType d : {DType::UInt8, DType::UInt16})
        for (int c = 1; c <= 4; ++c)
            for (const char* cs : {"sRGB", "Linear", ""})
                for (int level : {-1, 0, 9})
                    for (bool withMd : {false, true}) {
                        BakedImage img = randomImage(37 + c, 23, c, d, uint32_t(c * 100 + level));
                        WriteOptions opt;
                        opt.colorSpace = cs;
                        opt.compression = level;
                        if (c == 4) img.channelNames = {"R", "G", "B", "A"};
                        if (c == 2) img.channelNames = {"Y", "A"};
                        const Metadata& m = withMd ? md : Metadata{};
                        CAPTURE(c);
                        CAPTURE(level);
                        CAPTURE(cs);
                        compared += testing::sameBytesWithAndWithoutDate(
                            dir, ".png", [&](const fs::path& f) { io::writePng(f, img, opt, m, "native"); },
                            [&](const fs::path& f) { io::openImageIO().write(f, img, opt, m, "oiio"); });
                    }
    MESSAGE(compared << " PNGs compared byte for byte");
}

TEST_CASE("PNG reader: OpenImageIO's header and values, bit for bit, for written, shipped and libpng-made PNGs") {
    const fs::path dir = testing::scratchDir("png_reader");
    std::vector<fs::path> files;
    int n = 0;
    for (DType d : {DType::UInt8, DType::UInt16})
        for (int c = 1; c <= 4; ++c) {
            BakedImage img = randomImage(19, 11, c, d, uint32_t(c));
            WriteOptions opt;
            opt.colorSpace = c % 2 ? "sRGB" : "Linear";
            const fs::path f = dir / ("w" + std::to_string(n++) + ".png");
            io::writePng(f, img, opt, {{"texbake:node", "n" + std::to_string(c)}}, "test");
            files.push_back(f);
        }
    for (const char* shipped : {"data/images/checker.png", "data/images/globe.png"})
        files.push_back(testing::sourcePath(shipped));
    struct Kind {
        int colour, depth;
        bool trns, interlace;
    };
    for (const Kind& k : {Kind{PNG_COLOR_TYPE_PALETTE, 8, false, false}, Kind{PNG_COLOR_TYPE_PALETTE, 2, true, false},
                          Kind{PNG_COLOR_TYPE_GRAY, 1, false, false}, Kind{PNG_COLOR_TYPE_GRAY, 4, true, true},
                          Kind{PNG_COLOR_TYPE_RGB, 8, false, true}, Kind{PNG_COLOR_TYPE_GRAY_ALPHA, 16, false, true}}) {
        const fs::path f = dir / ("l" + std::to_string(n++) + ".png");
        writeWithLibpng(f, 13, 9, k.colour, k.depth, k.trns, k.interlace);
        files.push_back(f);
    }
    for (const fs::path& f : files) {
        CAPTURE(f.string());
        OIIO::ImageSpec config;
        config.attribute("oiio:UnassociatedAlpha", 1);
        auto in = OIIO::ImageInput::open(f.string(), &config);
        REQUIRE(in);
        const OIIO::ImageSpec& s = in->spec();
        io::ImageReader mine(f.string(), f.string(), "cannot read image");
        const io::ImageHeader& h = mine.header();
        CHECK(h.width == s.width);
        CHECK(h.height == s.height);
        CHECK(h.channels == s.nchannels);
        CHECK(h.typeName == std::string(s.format.c_str()));
        CHECK(h.dtype == io::dtypeOf(s.format));
        CHECK(h.channelNames == s.channelnames);
        for (const char* key : {"oiio:ColorSpace", "texbake:node"})
            CHECK(h.attribute(key) == s.get_string_attribute(key));
        CHECK(readFloatWith(f.string(), false) == readFloatWith(f.string(), true));
        // In the file's own type too (stitch reads so).
        const size_t count = size_t(s.width) * s.height * s.nchannels * (s.format == OIIO::TypeDesc::UINT16 ? 2 : 1);
        std::vector<uint8_t> a(count), b(count);
        mine.read(h.channels, h.dtype, a.data());
        REQUIRE(in->read_image(0, 0, 0, s.nchannels, s.format, b.data()));
        CHECK(a == b);
    }
    MESSAGE(files.size() << " PNGs read both ways");
}

TEST_CASE("PNG reader: a damaged PNG is one error line naming the file, nothing else read") {
    const fs::path dir = testing::scratchDir("png_damaged");
    BakedImage img = randomImage(40, 30, 3, DType::UInt8, 7);
    const fs::path good = dir / "good.png";
    io::writePng(good, img, WriteOptions{}, {}, "test");
    const std::string bytes = testing::slurp(good);
    // A flipped byte in the pixel data (the IDAT CRC, then zlib, catch it),
    // and the file cut in its pixel data.
    std::string flipped = bytes;
    const size_t idat = bytes.find("IDAT");
    REQUIRE(idat != std::string::npos);
    flipped[idat + 20] = char(flipped[idat + 20] ^ 0x55);
    for (const auto& damaged : {std::pair<std::string, std::string>{"flipped.png", flipped},
                                {"cut.png", bytes.substr(0, idat + 30)}}) {
        const std::string& name = damaged.first;
        const std::string& content = damaged.second;
        CAPTURE(name);
        testing::writeFile(dir / name, content);
        try {
            // The header may read well (the damage is in the pixels): the read fails.
            io::ImageReader r((dir / name).string(), "where", "cannot read image");
            std::vector<float> px(size_t(r.header().width) * r.header().height * r.header().channels);
            r.read(r.header().channels, DType::Float, px.data());
            FAIL("read without an error");
        } catch (const Error& e) {
            const std::string m = e.what();
            // The cut file fails texbake's chunk-length check (checkStructure)
            // before libpng sees it; the flipped byte fails in libpng.
            CHECK(m.rfind(name == "cut.png" ? "where: cannot read image: PNG chunk IDAT"
                                            : "where: cannot read image: PNG read error: ", 0) == 0);
            CHECK(m.find('\n') == std::string::npos);
        }
    }
}

// The image node refuses an image over --limit image-texels from its header,
// before any pixel is decoded (docs/limits.md): a 64×64 PNG whose IHDR says
// 60000×60000 (CRC recomputed, so libpng takes it) must fail with the
// limit's message, not with a 10 GB allocation or a decode error.
TEST_CASE("PNG reader: a header over the texel limit is refused before anything is decoded") {
    const fs::path dir = testing::scratchDir("png_limit");
    BakedImage img = randomImage(64, 64, 3, DType::UInt8, 3);
    const fs::path small = dir / "small.png";
    io::writePng(small, img, WriteOptions{}, {}, "test");
    std::string bytes = testing::slurp(small);
    REQUIRE(bytes.substr(12, 4) == "IHDR");
    auto put32 = [&](size_t at, uint32_t v) {
        for (int k = 0; k < 4; ++k) bytes[at + size_t(k)] = char(v >> (24 - 8 * k));
    };
    put32(16, 60000);
    put32(20, 60000);
    put32(29, uint32_t(crc32(0, reinterpret_cast<const Bytef*>(bytes.data() + 12), 17)));  // type + 13 data bytes
    testing::writeFile(dir / "huge.png", bytes);
    io::ImageReader header((dir / "huge.png").string(), "w", "cannot read image");
    CHECK(header.header().width == 60000);
    testing::writeFile(dir / "g.json", R"({"version":1,"resolution":[8,8],"nodes":{"i":{"type":"image","filename":"huge.png"}},"outputs":[{"node":"i","file":"o.png"}]})");
    auto r = testing::runInProcess("render " + (dir / "g.json").string());
    CHECK(r.status == 1);
    CHECK(r.err.find("is 60000x60000, larger than the limit of") != std::string::npos);
    CHECK(!fs::exists(dir / "o.png"));
}

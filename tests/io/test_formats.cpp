// The formats table against the files the writer makes: every option the
// graph format allows (dtype, encoding, compression), for every format and
// extension, in lower and upper case, read back with OpenImageIO.

#include <OpenImageIO/hash.h>
#include <OpenImageIO/imageio.h>

#include <cctype>
#include <cmath>
#include <map>

#include "doctest/doctest.h"
#include "helpers.h"
#include "io/formats.h"
#include "io/oiio_types.h"
#include "io/sha1.h"
#include "texbake/bake.h"
#include "texbake/graph.h"

namespace fs = std::filesystem;
using namespace texbake;

namespace {

/// Bakes a 64×64 image of `node` (default: a grey of linear value 0.5)
/// through the graph parser, the baker and the writer, as `render` does.
fs::path bakeWith(const fs::path& dir, const std::string& file, const std::string& extra,
                  const std::string& node = R"({"type": "constant", "value": 0.5})") {
    std::string text = R"({"version": 1, "resolution": [64, 64],
        "nodes": {"c": )" + node + R"(},
        "outputs": [{"node": "c", "file": ")" + file + "\"" + extra + "}]}";
    Graph g = Graph::parse(text, "formats.json", dir);
    auto cg = compile(g, {});
    BakeOptions bo;
    bo.threads = 1;
    auto images = bake(*cg, bo);
    fs::path out = dir / file;
    writeImagesAtomic({out}, images, {cg->outputs[0].write}, {});
    return out;
}

std::string upper(std::string s) {
    for (char& c : s) c = char(std::toupper(static_cast<unsigned char>(c)));
    return s;
}

}  // namespace

TEST_CASE("every format, extension (any case), dtype and encoding the graph allows is what the file holds") {
    fs::path dir = testing::scratchDir("formats");
    int files = 0;
    for (const io::ImageFormat& f : io::imageFormats()) {
        for (const char* e : f.extensions) {
            for (const std::string& ext : {std::string(e), upper(e)}) {
                for (DType d : f.dtypes) {
                    for (const char* enc : {"sRGB", "linear"}) {
                        // JPEG holds sRGB only: linear values are refused (the next case).
                        if (std::string(f.name) == "JPEG" && std::string(enc) == "linear") continue;
                        std::string name = std::string("x_") + io::dtypeName(d) + "_" + enc + ext;
                        fs::path p = bakeWith(dir, name, std::string(R"(, "dtype": ")") + io::dtypeName(d) +
                                                             R"(", "encoding": ")" + enc + "\"");
                        INFO(p.string());
                        auto in = OIIO::ImageInput::open(p.string());
                        REQUIRE(in);
                        CHECK(std::string(in->format_name()) == f.oiioName);
                        CHECK(io::dtypeOf(in->spec().format) == d);
                        const OIIO::ImageSpec& spec = in->spec();
                        std::vector<float> v(size_t(spec.width) * spec.height * spec.nchannels);
                        REQUIRE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, v.data()));
                        // A grey node is one channel, except in a three-channel-only format.
                        CHECK(spec.nchannels == (f.rgbOnly ? 3 : 1));
                        // Pixel (0, 0) holds linear ≈ 0.5; sRGB's encoding of 0.5 is
                        // 1.055·0.5^(1/2.4) − 0.055 = 0.7354 (IEC 61966-2-1).
                        const double want = std::string(enc) == "sRGB" ? 0.7354 : 0.5;
                        // One 8-bit step; RGBE's 8-bit mantissa (HDR) about as coarse.
                        const double tol = d == DType::UInt8 || std::string(f.oiioName) == "hdr" ? 1.0 / 255 + 1e-3 : 2e-3;
                        CHECK(std::abs(v[0] - want) < tol);
                        ++files;
                    }
                }
            }
        }
    }
    // Two cases × two encodings × (dtypes per extension), less JPEG's linear (2 extensions × 2 cases).
    CHECK(files == 2 * 2 * (2 + 1 + 1 + 3 + 3 + 2 + 1 + 3) - 4);
}

TEST_CASE("a JPEG of linear values is refused with the reason (it was tagged sRGB); sRGB and encoding names in any case") {
    // Before: -o lin.jpg --encoding linear wrote a file OpenImageIO reads
    // back as oiio:ColorSpace "sRGB" (Exif:ColorSpace 1).
    fs::path dir = testing::scratchDir("formats_jpeg");
    testing::writeFile(dir / "g.json", R"({"version": 1, "resolution": [8, 8], "nodes": {"c": {"type": "constant", "value": 0.5},
        "h": {"type": "fbm"}, "n": {"type": "normalmap", "height": "h"}},
        "outputs": [{"node": "c", "file": "c.png"}]})");
    const std::string g = (dir / "g.json").string();
    for (const std::string& args : {" -o " + (dir / "lin.jpg").string() + " --encoding linear",
                                    " --node n -o " + (dir / "normal.jpg").string()}) {
        INFO(args);
        auto r = testing::runInProcess("render " + g + args);
        CHECK(r.status == 1);
        CHECK(r.err.find("JPEG files hold sRGB colour") != std::string::npos);
    }
    CHECK(!fs::exists(dir / "lin.jpg"));
    CHECK(!fs::exists(dir / "normal.jpg"));
    // Encoding names in any case, in the graph and on the command line (graph "srgb" and --encoding SRGB were refused).
    auto r = testing::runInProcess("render " + g + " -o " + (dir / "a.png").string() + " --encoding SRGB --quiet");
    CHECK_MESSAGE(r.status == 0, r.err);
    r = testing::runInProcess("render " + g + " -o " + (dir / "b.png").string() + " --set outputs.0.encoding=srgb --quiet");
    CHECK_MESSAGE(r.status == 0, r.err);
    testing::writeFile(dir / "img.json", std::string(R"({"version": 1, "resolution": [4, 4], "nodes": {"i": {"type": "image", "filename": ")") +
                                             (dir / "a.png").string() + R"(", "encoding": "SRGB"}}, "outputs": [{"node": "i", "file": "i.exr"}]})");
    r = testing::runInProcess("render " + (dir / "img.json").string() + " --quiet");
    CHECK_MESSAGE(r.status == 0, r.err);
}

TEST_CASE("an image node without an encoding reads a file tagged linear as linear (texbake's own linear PNGs)") {
    // A normal map written as an 8-bit PNG tagged linear (gAMA 1.0) was
    // decoded as sRGB (RMS 0.227 off). The file's tag decides where the graph
    // says nothing; untagged 8-bit files stay sRGB. Expected values: the
    // written file's own 8-bit codes read back by OpenImageIO, as linear.
    fs::path dir = testing::scratchDir("formats_tag");
    testing::writeFile(dir / "w.json", R"({"version": 1, "resolution": [16, 16], "nodes": {"u": {"type": "uv"}},
        "outputs": [{"node": "u", "file": "lin.png", "encoding": "linear"}, {"node": "u", "file": "srgb.png"}]})");
    REQUIRE(testing::runInProcess("render " + (dir / "w.json").string() + " --quiet").status == 0);
    for (const char* file : {"lin.png", "srgb.png"}) {
        INFO(file);
        auto in = OIIO::ImageInput::open((dir / file).string());
        REQUIRE(in);
        std::vector<float> codes(16 * 16 * 3);
        REQUIRE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, codes.data()));  // code / 255
        testing::writeFile(dir / "r.json", std::string(R"({"version": 1, "resolution": [16, 16], "nodes": {"i": {"type": "image", "filter": "point", "filename": ")") +
                                               (dir / file).string() + R"("}}, "outputs": [{"node": "i", "file": "r.exr", "dtype": "float"}]})");
        auto v = testing::bakeFloat(testing::slurp(dir / "r.json"));
        REQUIRE(v.size() == codes.size());
        const bool linear = std::string(file) == "lin.png";
        double worst = 0;
        for (size_t k = 0; k < v.size(); ++k) {
            const double c = codes[k];
            const double want = linear ? c : (c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));  // IEC 61966-2-1
            worst = std::max(worst, std::abs(v[k] - want));
        }
        CHECK(worst < 1e-5);
    }
}

TEST_CASE("PNG compression is honoured for .png and .PNG alike (UPPER.PNG was written at the default level)") {
    fs::path dir = testing::scratchDir("formats_png");
    for (const std::string ext : {".png", ".PNG", ".Png"}) {
        INFO(ext);
        const std::string ramp = R"({"type": "uv"})";
        auto stored = fs::file_size(bakeWith(dir, "level0" + ext, R"(, "compression": 0)", ramp));
        auto small = fs::file_size(bakeWith(dir, "level9" + ext, R"(, "compression": 9)", ramp));
        // Level 0 stores the 64×64×3 bytes uncompressed (plus filter bytes and
        // chunks); level 9 packs this smooth ramp (3 of 4 bytes repeat) far smaller.
        CHECK(stored >= 64 * 64 * 3);
        CHECK(small * 4 < stored);
    }
}

TEST_CASE("extensions are found in any case, and only the table's") {
    CHECK(io::formatForPath("a/b/UPPER.PNG") == io::formatForPath("x.png"));
    CHECK(io::formatForPath("x.JpEg") == io::formatForPath("x.jpg"));
    CHECK(io::formatForPath("x.TIFF") == io::formatForPath("x.tif"));
    CHECK(io::formatForPath("x.bmp") == nullptr);
    CHECK(io::formatForPath("png") == nullptr);
    CHECK(io::extensionList() == ".png, .jpg, .tif, .exr, .hdr or .tx");
}

namespace {
/// The chunks of a PNG file, by type, with their data (PNG spec, section 5.3:
/// 8-byte signature, then length (big-endian), type, data, CRC).
std::map<std::string, std::string> pngChunks(const fs::path& p) {
    const std::string b = testing::slurp(p);
    std::map<std::string, std::string> chunks;
    REQUIRE(b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
    for (size_t at = 8; at + 12 <= b.size();) {
        const auto u = [&](size_t i) { return uint32_t(uint8_t(b[i])); };
        const uint32_t len = u(at) << 24 | u(at + 1) << 16 | u(at + 2) << 8 | u(at + 3);
        chunks[b.substr(at + 4, 4)] = b.substr(at + 8, len);
        at += 12 + len;
    }
    return chunks;
}
}  // namespace

TEST_CASE("files say their colour space where readers look: oiio:ColorSpace, and PNG's sRGB or gAMA chunk") {
    fs::path dir = testing::scratchDir("colorspace");
    struct Case {
        const char* file;
        const char* extra;
        const char* space;
    };
    for (const Case& c : {Case{"s8.png", "", "sRGB"}, Case{"l16.png", R"(, "dtype": "uint16", "encoding": "linear")", "Linear"},
                          Case{"l.exr", "", "Linear"}, Case{"s.tif", "", "sRGB"},
                          // TIFF records sRGB as Exif ColorSpace 1 and has no code for linear:
                          // read back, a linear TIFF makes no colour-space claim at all.
                          Case{"l.tif", R"(, "dtype": "float")", ""}}) {
        INFO(std::string(c.file));
        fs::path p = bakeWith(dir, c.file, c.extra);
        auto in = OIIO::ImageInput::open(p.string());
        REQUIRE(in);
        CHECK(in->spec().get_string_attribute("oiio:ColorSpace") == c.space);
        if (p.extension() != ".png") continue;
        auto chunks = pngChunks(p);
        if (std::string(c.space) == "sRGB") {
            CHECK(chunks.count("sRGB") == 1);
        } else {
            // gAMA holds 100000 × the file gamma: 1.0 for linear values, and no sRGB chunk.
            REQUIRE(chunks.count("gAMA") == 1);
            const std::string& g = chunks["gAMA"];
            REQUIRE(g.size() == 4);
            CHECK((uint32_t(uint8_t(g[0])) << 24 | uint32_t(uint8_t(g[1])) << 16 | uint32_t(uint8_t(g[2])) << 8 |
                   uint32_t(uint8_t(g[3]))) == 100000u);
            CHECK(chunks.count("sRGB") == 0);
        }
    }
}

// The graph hash every file records (texbake:graph_sha1). Expected digests:
// FIPS 180-2's appendix A examples ("abc", the 448-bit two-block message, a
// million "a"), the empty string's well-known digest, and OpenImageIO's
// SHA1 (which texbake used before it had its own) on lengths either side of
// the block and padding boundaries (55/56 bytes: one padded block or two).
TEST_CASE("sha1Hex: FIPS 180 test vectors, and OpenImageIO's SHA-1 across the padding boundaries") {
    auto hex = [](const std::string& s) { return io::sha1Hex(s.data(), s.size()); };
    CHECK(hex("") == "DA39A3EE5E6B4B0D3255BFEF95601890AFD80709");
    CHECK(hex("abc") == "A9993E364706816ABA3E25717850C26C9CD0D89D");
    CHECK(hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") == "84983E441C3BD26EBAAE4AA1F95129E5E54670F1");
    CHECK(hex(std::string(1000000, 'a')) == "34AA973CD4C4DAA4F61EEB2BDBAD27316534016F");
    std::string bytes;
    uint32_t state = 12345;
    for (int i = 0; i < 300; ++i) {
        state = state * 1664525u + 1013904223u;
        bytes += char(state >> 24);
    }
    for (size_t n : {size_t(1), size_t(54), size_t(55), size_t(56), size_t(57), size_t(63), size_t(64), size_t(65),
                     size_t(119), size_t(120), size_t(128), size_t(200), size_t(300)}) {
        CAPTURE(n);
        CHECK(io::sha1Hex(bytes.data(), n) == OIIO::SHA1::digest(bytes.data(), n));
    }
}

// The real executable: bad inputs give their documented one-line error, a
// non-zero exit and no file; good inputs write images; probe prints JSON.

#include <doctest/doctest.h>

#include <algorithm>
#include <fstream>
#include <thread>

#include <sys/stat.h>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include "helpers.h"

namespace fs = std::filesystem;
using testing::runTexbake;

namespace {

struct BadCase {
    const char* name;
    const char* graph;
    const char* message;  ///< stderr after "texbake: error: <file>: " (or "<file>" for ":line:col")
};

// One case per class of bad input in the core issue; the expected messages
// are the product's documented wording (docs/errors.md).
const BadCase kBadCases[] = {
    {"syntax", "{\"version\": 1,\n \"nodes\": {\"a\": {\"type\": \"checkerboard\",, }}}",
     ":2:41: JSON syntax error: syntax error while parsing object key - unexpected ','; expected string literal"},
    {"unknown type", R"({"version":1,"nodes":{"c":{"type":"checkerbord"}},"outputs":[{"node":"c","file":"c.png"}]})",
     "/nodes/c/type: unknown node type \"checkerbord\"; did you mean \"checkerboard\"? (see `texbake nodes`)"},
    {"unknown key", R"({"version":1,"nodes":{"c":{"type":"checkerboard","tex3":1}},"outputs":[{"node":"c","file":"c.png"}]})",
     "/nodes/c/tex3: unknown parameter \"tex3\" for checkerboard; did you mean \"tex1\"?"},
    {"unknown enum", R"({"version":1,"nodes":{"c":{"type":"checkerboard","aamode":"closedfrom"}},"outputs":[{"node":"c","file":"c.png"}]})",
     "/nodes/c/aamode: unknown value \"closedfrom\"; did you mean \"closedform\"? (choices: none, closedform, supersample)"},
    {"compression on exr", R"({"version":1,"nodes":{"c":{"type":"checkerboard"}},"outputs":[{"node":"c","file":"c.exr","compression":3}]})",
     "/outputs/0/compression: compression is a PNG option (the zlib level); .exr files have none here"},
    {"compression level", R"({"version":1,"nodes":{"c":{"type":"checkerboard"}},"outputs":[{"node":"c","file":"c.png","compression":10}]})",
     "/outputs/0/compression: expected a zlib level from 0 (none, fastest) to 9 (smallest), got the number 10"},
    {"wrong value type", R"({"version":1,"nodes":{"c":{"type":"checkerboard","dimension":"two"}},"outputs":[{"node":"c","file":"c.png"}]})",
     "/nodes/c/dimension: expected an integer, got the string \"two\""},
    {"wrong float type", R"({"version":1,"nodes":{"m":{"type":"mapping","kind":"uv","uscale":"8"},"c":{"type":"uv","mapping":"m"}},"outputs":[{"node":"c","file":"c.png"}]})",
     "/nodes/m/uscale: expected a number, got the string \"8\""},
    {"wrong bool type", R"({"version":1,"nodes":{"i":{"type":"image","filename":"corrupt.png","invert":"yes"}},"outputs":[{"node":"i","file":"c.png"}]})",
     "/nodes/i/invert: expected true or false, got the string \"yes\""},
    {"wrong string type", R"({"version":1,"nodes":{"i":{"type":"image","filename":3}},"outputs":[{"node":"i","file":"c.png"}]})",
     "/nodes/i/filename: expected a string, got the number 3"},
    {"wrong vector type", R"({"version":1,"nodes":{"m":{"type":"mapping","kind":"planar","v1":[1,2]},"c":{"type":"uv","mapping":"m"}},"outputs":[{"node":"c","file":"c.png"}]})",
     "/nodes/m/v1: expected [x, y, z], got an array of 2"},
    {"wrong value type", R"({"version":1,"nodes":{"c":{"type":"constant","value":"red"}},"outputs":[{"node":"c","file":"c.png"}]})",
     "/nodes/c/value: expected a number or [r, g, b], got the string \"red\""},
    {"wrong mapping type", R"({"version":1,"nodes":{"c":{"type":"uv","mapping":[1,2,3]}},"outputs":[{"node":"c","file":"c.png"}]})",
     "/nodes/c/mapping: expected a mapping: a node name or an inline {\"type\": \"mapping\", ...}, got an array of 3"},
    {"wrong transform type", R"({"version":1,"nodes":{"m":{"type":"mapping","kind":"solid","transform":{"scale":2}},"c":{"type":"noise","mapping":"m"}},"outputs":[{"node":"c","file":"c.png"}]})",
     "/nodes/m/transform: expected an array of transform steps, got an object"},
    {"empty graph", R"({})", "/version: the graph needs \"version\": 1"},
    {"wrong texture type", R"({"version":1,"nodes":{"c":{"type":"scale","tex1":true}},"outputs":[{"node":"c","file":"c.png"}]})",
     "/nodes/c/tex1: expected a texture: a number, [r, g, b], a node name or an inline node, got true"},
    {"dangling reference", R"({"version":1,"nodes":{"c":{"type":"checkerboard","tex1":"drak"},"dark":{"type":"constant","value":1}},"outputs":[{"node":"c","file":"c.png"}]})",
     "/nodes/c/tex1: no node named \"drak\"; did you mean \"dark\"?"},
    {"cycle", R"({"version":1,"nodes":{"a":{"type":"scale","tex1":"b"},"b":{"type":"mix","tex2":"a"}},"outputs":[{"node":"a","file":"c.png"}]})",
     "/nodes/a: cycle: a -> b -> a"},
    {"cycle through inline nodes", R"({"version":1,"nodes":{"a":{"type":"scale","tex1":{"type":"mix","tex1":"a"}}},"outputs":[{"node":"a","file":"c.png"}]})",
     "/nodes/a: cycle: a -> /nodes/a/tex1 -> a"},
    {"rgb where float is needed", R"({"version":1,"nodes":{"a":{"type":"mix","amount":"u"},"u":{"type":"uv"}},"outputs":[{"node":"a","file":"c.png"}]})",
     "/nodes/a/amount: expects a float texture, but \"u\" is RGB"},
    {"texture used as mapping", R"({"version":1,"nodes":{"a":{"type":"checkerboard","mapping":"a"}},"outputs":[{"node":"a","file":"c.png"}]})",
     "/nodes/a/mapping: \"a\" is a checkerboard texture, not a mapping"},
    {"2D mapping for a 3D texture", R"({"version":1,"nodes":{"m":{"type":"mapping","kind":"uv"},"a":{"type":"checkerboard","dimension":3,"mapping":"m"}},"outputs":[{"node":"a","file":"c.png"}]})",
     "/nodes/a/mapping: this texture needs a 3D mapping (kind solid), but \"m\" is 2D"},
    {"unknown mapping kind", R"({"version":1,"nodes":{"m":{"type":"mapping","kind":"spherica"},"a":{"type":"uv","mapping":"m"}},"outputs":[{"node":"a","file":"c.png"}]})",
     "/nodes/m/kind: unknown mapping kind \"spherica\"; did you mean \"spherical\"? (choices: uv, spherical, cylindrical, planar, solid)"},
    {"no outputs", R"({"version":1,"nodes":{},"outputs":[]})", "/outputs: the graph has no outputs (or use --node NAME)"},
    {"output of unknown node", R"({"version":1,"nodes":{"dots":{"type":"dots"}},"outputs":[{"node":"dot","file":"c.png"}]})",
     "/outputs/0/node: no node named \"dot\"; did you mean \"dots\"?"},
    {"unknown output format", R"({"version":1,"nodes":{"a":{"type":"constant","value":1}},"outputs":[{"node":"a","file":"c.bmpx"}]})",
     "/outputs/0/file: unknown image format for \"c.bmpx\" (use .png, .jpg, .tif, .exr, .hdr or .tx)"},
    {"dtype the format cannot hold", R"({"version":1,"nodes":{"a":{"type":"constant","value":1}},"outputs":[{"node":"a","file":"c.png","dtype":"half"}]})",
     "/outputs/0/dtype: .png files cannot hold half (choices: uint8, uint16)"},
    {"non-finite literal", R"({"version":1,"nodes":{"a":{"type":"constant","value":1e999}},"outputs":[{"node":"a","file":"c.png"}]})",
     "JSON error: number overflow parsing '1e999' (numbers must be finite)"},
    {"unknown top-level key", R"({"version":1,"resolutoin":[4,4],"nodes":{},"outputs":[]})",
     "/resolutoin: unknown key \"resolutoin\" in the graph; did you mean \"resolution\"?"},
    {"bad resolution", R"({"version":1,"resolution":[0,4],"nodes":{"a":{"type":"uv"}},"outputs":[{"node":"a","file":"c.png"}]})",
     "/resolution: expected [width, height], two positive integers, got [0,4]"},
    {"unknown shape", R"({"version":1,"surface":{"shape":"sphre"},"nodes":{"a":{"type":"uv"}},"outputs":[{"node":"a","file":"c.png"}]})",
     "/surface/shape: unknown shape \"sphre\"; did you mean \"sphere\"? (choices: plane, sphere, cylinder)"},
    {"camera looking nowhere", R"({"version":1,"camera":{"type":"perspective","eye":[0,0,1],"look_at":[0,0,1]},"nodes":{"a":{"type":"uv"}},"outputs":[{"node":"a","file":"c.png"}]})",
     "/camera/look_at: look_at must differ from eye"},
    {"missing version", R"({"nodes":{"a":{"type":"uv"}},"outputs":[{"node":"a","file":"c.png"}]})",
     "/version: the graph needs \"version\": 1"},
    {"out of range", R"({"version":1,"nodes":{"a":{"type":"checkerboard","aamode":"supersample","strata":0}},"outputs":[{"node":"a","file":"c.png"}]})",
     "/nodes/a/strata: 0 is out of range (must be [1, 64])"},
    {"bad transform step", R"({"version":1,"nodes":{"m":{"type":"mapping","kind":"solid","transform":[{"rotat":{"angle":3,"axis":[0,0,1]}}]},"a":{"type":"checkerboard","dimension":3,"mapping":"m"}},"outputs":[{"node":"a","file":"c.png"}]})",
     "/nodes/m/transform/0/rotat: unknown transform step \"rotat\"; did you mean \"rotate\"? (choices: translate, scale, rotate, matrix)"},
    {"missing image", R"({"version":1,"nodes":{"i":{"type":"image","filename":"missing.png"}},"outputs":[{"node":"i","file":"o.png"}]})",
     "/nodes/i/filename: no image file @DIR@/missing.png"},
    {"a directory as an image", R"({"version":1,"nodes":{"i":{"type":"image","filename":"."}},"outputs":[{"node":"i","file":"o.png"}]})",
     "/nodes/i/filename: @DIR@/. is a directory, not an image"},
    {"corrupt image", R"({"version":1,"nodes":{"i":{"type":"image","filename":"corrupt.png"}},"outputs":[{"node":"i","file":"o.png"}]})",
     "/nodes/i/filename: cannot read image @DIR@/corrupt.png: Not a PNG file"},
    {"image without a file name", R"({"version":1,"nodes":{"i":{"type":"image"}},"outputs":[{"node":"i","file":"o.png"}]})",
     "/nodes/i: image needs \"filename\" (image file, relative to the graph's folder)"},
    {"unknown image encoding", R"({"version":1,"nodes":{"i":{"type":"image","filename":"@SRC@/data/images/checker.png","encoding":"srbg"}},"outputs":[{"node":"i","file":"o.png"}]})",
     "/nodes/i/encoding: unknown encoding \"srbg\"; did you mean \"sRGB\"? (choices: sRGB, linear, gamma <g>)"},
    {"unknown wrap mode", R"({"version":1,"nodes":{"i":{"type":"image","filename":"x.png","wrap":"mirror"}},"outputs":[{"node":"i","file":"o.png"}]})",
     "/nodes/i/wrap: unknown value \"mirror\" (choices: repeat, black, clamp)"},
    {"output escaping the graph's folder", R"({"version":1,"nodes":{"a":{"type":"uv"}},"outputs":[{"node":"a","file":"../escape.png"}]})",
     "/outputs/0/file: \"../escape.png\" is outside the graph's folder (use --allow-any-path to allow it)"},
    {"absolute output path outside the folder", R"({"version":1,"nodes":{"a":{"type":"uv"}},"outputs":[{"node":"a","file":"/tmp/texbake_abs.png"}]})",
     "/outputs/0/file: \"/tmp/texbake_abs.png\" is outside the graph's folder (use --allow-any-path to allow it)"},
    {"nested supersampling over the limit", R"({"version":1,"nodes":{"a":{"type":"checkerboard","aamode":"supersample","strata":64,"tex1":{"type":"checkerboard","aamode":"supersample","strata":2}}},"outputs":[{"node":"a","file":"o.png"}]})",
     "/nodes/a/tex1/tex1: nested supersampling would take 16384 samples per pixel, over the limit of 4096"},
    {"antialias nested over the limit", R"({"version":1,"nodes":{"a":{"type":"antialias","strata":16,"tex":{"type":"antialias","strata":16,"tex":"c"}},"c":{"type":"checkerboard"}},"outputs":[{"node":"a","file":"o.png"}]})",
     "/nodes/a/tex/tex: nested supersampling would take 65536 samples per pixel, over the limit of 4096"},
    {"antialias without its input", R"({"version":1,"nodes":{"a":{"type":"antialias","strata":4}},"outputs":[{"node":"a","file":"o.png"}]})",
     "/nodes/a: antialias needs \"tex\" (the subgraph to average (a node, inline node or literal))"},
    {"antialias: an unknown inside", R"({"version":1,"nodes":{"a":{"type":"antialias","tex":0.5,"inside":"points"}},"outputs":[{"node":"a","file":"o.png"}]})",
     "/nodes/a/inside: unknown value \"points\"; did you mean \"point\"? (choices: filter, point)"},
    {"error in an unreachable node", R"({"version":1,"nodes":{"a":{"type":"uv"},"b":{"type":"mix","amout":1}},"outputs":[{"node":"a","file":"c.png"}]})",
     "/nodes/b/amout: unknown parameter \"amout\" for mix; did you mean \"amount\"?"},
};

}  // namespace

TEST_CASE("every bad-input class gives its documented error, a non-zero exit and writes nothing") {
    fs::path dir = testing::scratchDir("bad");
    testing::writeFile(dir / "corrupt.png", "not a png");  // a fixture: a PNG name, garbage inside
    for (const BadCase& c : kBadCases) {
        fs::path g = dir / "graph.json";
        auto fill = [&](std::string text) {
            for (auto [key, value] : {std::pair<std::string, std::string>{"@DIR@", dir.string()},
                                      {"@SRC@", TEXBAKE_SOURCE_DIR}})
                for (size_t at; (at = text.find(key)) != std::string::npos;) text.replace(at, key.size(), value);
            return text;
        };
        testing::writeFile(g, fill(c.graph));
        const std::string message = fill(c.message);
        const bool renderOnly = std::string(c.name).find("output") != std::string::npos;
        for (const char* cmd : {"render", "validate"}) {
            if (renderOnly && std::string(cmd) == "validate") continue;  // output paths are checked when rendering
            // In-process, through the executable's own entry point (texbake::cli::main):
            // the same message and status without a process start each.
            auto r = testing::runInProcess(std::string(cmd) + " " + g.string());
            INFO("case: " << std::string(c.name) << " (" << std::string(cmd) << ")");
            CHECK(r.status == 1);
            CHECK(r.err == "texbake: error: " + g.string() + (message[0] == ':' ? "" : ": ") + message + "\n");
        }
        size_t files = 0;
        for (auto& e : fs::directory_iterator(dir))
            files += e.path().filename() != "graph.json" && e.path().filename() != "corrupt.png";
        CHECK_MESSAGE(files == 0, "case " << std::string(c.name) << " wrote a file");
    }
}

TEST_CASE("the executable gives the same message, status and no file as the in-process entry point") {
    // A handful of the corpus through a real process: exit codes and
    // "nothing written" are properties of the executable, not only of cli::main.
    fs::path dir = testing::scratchDir("bad_exe");
    const BadCase* picks[] = {&kBadCases[0], &kBadCases[1], &kBadCases[4]};
    for (const BadCase* c : picks) {
        fs::path g = dir / "graph.json";
        testing::writeFile(g, c->graph);
        for (const char* cmd : {"render", "validate"}) {
            INFO("case: " << std::string(c->name) << " (" << std::string(cmd) << ")");
            auto exe = testing::runExecutable(std::string(cmd) + " " + g.string());
            auto in = testing::runInProcess(std::string(cmd) + " " + g.string());
            CHECK(exe.status == 1);
            CHECK(exe.status == in.status);
            CHECK(exe.err == "texbake: error: " + g.string() + (c->message[0] == ':' ? "" : ": ") + c->message + "\n");
            CHECK(exe.err == in.err);
            CHECK(exe.out == in.out);
        }
        size_t files = 0;
        for (auto& e : fs::directory_iterator(dir)) files += e.path().filename() != "graph.json";
        CHECK(files == 0);
    }
}

namespace {

/// A small valid image of each format, written by OpenImageIO (not texbake),
/// so the truncations below start from files texbake did not make.
std::string validImageBytes(const fs::path& file, OIIO::TypeDesc type) {
    const int w = 32, h = 32;
    std::vector<float> px(w * h * 3);
    for (size_t i = 0; i < px.size(); ++i) px[i] = float((i * 37) % 101) / 100;
    auto out = OIIO::ImageOutput::create(file.string());
    REQUIRE(out);
    REQUIRE(out->open(file.string(), OIIO::ImageSpec(w, h, 3, type)));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    out->close();
    return testing::slurp(file);
}

size_t lines(const std::string& s) { return size_t(std::count(s.begin(), s.end(), '\n')); }

}  // namespace

TEST_CASE("truncated and garbage image files: one error line in texbake's format, exit status, nothing written") {
    fs::path dir = testing::scratchDir("bad_images");
    struct Format {
        const char* ext;
        OIIO::TypeDesc type;
    };
    const Format formats[] = {{"png", OIIO::TypeDesc::UINT8},
                              {"jpg", OIIO::TypeDesc::UINT8},
                              {"tif", OIIO::TypeDesc::UINT16},
                              {"exr", OIIO::TypeDesc::HALF},
                              {"hdr", OIIO::TypeDesc::FLOAT}};
    for (const Format& f : formats) {
        const std::string bytes = validImageBytes(dir / (std::string("valid.") + f.ext), f.type);
        fs::remove(dir / (std::string("valid.") + f.ext));
        // Every cut fails, including those a library "recovers" from: libjpeg
        // pads a JPEG cut in its scan data with grey and libtiff reads a cut
        // strip as zeros, each with an error OIIO records but does not return.
        const std::pair<const char*, std::string> cuts[] = {
            {"header", bytes.substr(0, 8)}, {"half", bytes.substr(0, bytes.size() / 2)}, {"garbage", std::string(200, 'x')}};
        for (const auto& [cutName, cutBytes] : cuts) {
            const std::string name = std::string(cutName) + "." + f.ext;
            const fs::path img = dir / name, g = dir / "g.json";
            testing::writeFile(img, cutBytes);
            testing::writeFile(g, R"({"version":1,"resolution":[8,8],"nodes":{"i":{"type":"image","filename":")" +
                                      name + R"("}},"outputs":[{"node":"i","file":"o.png"}]})");
            INFO("file " << name);
            auto r = testing::runInProcess("render " + g.string());
            // The graph, the parameter's JSON Pointer, the file, one reason; no
            // second line (OIIO's multi-line text, libpng's own "libpng error:").
            const std::string prefix =
                "texbake: error: " + g.string() + ": /nodes/i/filename: cannot read image " + img.string() + ": ";
            CHECK(r.status == 1);
            CHECK(r.err.rfind(prefix, 0) == 0);
            CHECK(r.err.size() > prefix.size() + 1);
            CHECK(lines(r.err) == 1);
            CHECK(r.err.find("libpng") == std::string::npos);
            CHECK(!fs::exists(dir / "o.png"));
            // diff and info read images too: the same one line, diff's exit 4.
            auto d = testing::runInProcess("diff " + img.string() + " " + img.string());
            CHECK(d.status == 4);
            CHECK(d.err.rfind("texbake: error: " + img.string() + ": cannot read image: ", 0) == 0);
            CHECK(lines(d.err) == 1);
            auto i = testing::runInProcess("info " + img.string());
            if (i.status != 0) {  // an 8-byte or half file may still have a readable header
                CHECK(i.status == 1);
                CHECK(lines(i.err) == 1);
            }
            fs::remove(img);
        }
    }
}

// An image file texbake refuses before the image library reads it: `why` in
// the one-line error of diff (exit 4), info, a graph's image node and sheet
// (exit 1), and nothing written.
static void refusedEverywhere(const fs::path& img, const std::string& why) {
    const fs::path dir = img.parent_path();
    auto d = testing::runInProcess("diff " + img.string() + " " + img.string());
    CHECK(d.status == 4);
    CHECK(d.err == "texbake: error: " + img.string() + ": cannot read image: " + why + "\n");
    auto i = testing::runInProcess("info " + img.string());
    CHECK(i.status == 1);
    CHECK(i.err == "texbake: error: " + img.string() + ": cannot read image: " + why + "\n");
    const fs::path g = dir / "g.json";
    testing::writeFile(g, R"({"version":1,"resolution":[8,8],"nodes":{"i":{"type":"image","filename":")" +
                              img.filename().string() + R"("}},"outputs":[{"node":"i","file":"o.png"}]})");
    auto r = testing::runInProcess("render " + g.string());
    CHECK(r.status == 1);
    CHECK(r.err == "texbake: error: " + g.string() + ": /nodes/i/filename: cannot read image " + img.string() + ": " + why + "\n");
    CHECK(!fs::exists(dir / "o.png"));
    // sheet reads its files through another path of the library: checked too.
    auto sh = testing::runInProcess("sheet -o " + (dir / "sheet.png").string() + " " + img.string());
    CHECK(sh.status == 1);
    CHECK(sh.err == "texbake: error: " + img.string() + ": cannot read image: " + why + "\n");
    CHECK(!fs::exists(dir / "sheet.png"));
}

// Found by the image fuzzer: a PNG chunk claiming more bytes than the file has
// made libpng allocate and clear that many (1.8 GB, ~9 s for a 529-byte file)
// before "hit end of file". texbake checks the chunk lengths first. Expected:
// the chunk, where it starts and both lengths, worked out from the bytes
// written here (a valid PNG with a 2^30-byte tEXt header put before IEND).
TEST_CASE("a PNG chunk longer than the file is an error before the image library sees it") {
    fs::path dir = testing::scratchDir("png_chunk");
    std::string bytes = validImageBytes(dir / "valid.png", OIIO::TypeDesc::UINT8);
    REQUIRE(bytes.size() > 20);
    REQUIRE(bytes.substr(bytes.size() - 8, 4) == "IEND");
    const size_t at = bytes.size() - 12;  // where IEND's header was
    const std::string chunk = std::string("\x40\x00\x00\x00", 4) + "tEXtComment";  // 2^30 bytes claimed, 7 there
    bytes = bytes.substr(0, at) + chunk;
    const fs::path img = dir / "long_chunk.png";
    testing::writeFile(img, bytes);
    refusedEverywhere(img, "PNG chunk tEXt at byte " + std::to_string(at) +
                               " claims 1073741824 bytes, but the file ends 7 bytes after its header");
}

// Found by the image fuzzer: OpenEXR allocates an attribute's declared size
// before reading it (1.3 GB and 3.6 s for a 720-byte file). texbake checks
// the sizes first. Expected: the attribute, where it starts and the lengths,
// worked out from the bytes written here (a valid EXR whose first
// attribute's size field is set to 2^30).
TEST_CASE("an OpenEXR attribute longer than the file is an error before the image library sees it") {
    fs::path dir = testing::scratchDir("exr_attribute");
    std::string bytes = validImageBytes(dir / "valid.exr", OIIO::TypeDesc::HALF);
    REQUIRE(bytes.size() > 40);
    const size_t nameEnd = bytes.find('\0', 8), typeEnd = bytes.find('\0', nameEnd + 1);
    REQUIRE(typeEnd != std::string::npos);
    const std::string name = bytes.substr(8, nameEnd - 8);
    const size_t sizeField = typeEnd + 1;
    bytes.replace(sizeField, 4, std::string("\x00\x00\x00\x40", 4));  // 2^30, little-endian
    const fs::path img = dir / "long_attribute.exr";
    testing::writeFile(img, bytes);
    refusedEverywhere(img, "OpenEXR attribute " + name + " at byte 8 claims 1073741824 bytes, but the file ends " +
                               std::to_string(bytes.size() - sizeField - 4) + " bytes after its size field");
}

// Found by the image fuzzer: OpenImageIO 2.4 reads a JPEG's Photoshop IPTC
// block (APP13) for as many bytes as the block declares, past the segment's
// end (AddressSanitizer: a heap over-read in decode_iptc_iim). texbake checks
// the declared size against the segment first. Expected: the segment, where it
// starts and both sizes, from the bytes written here (a valid JPEG with an
// APP13 segment put after its SOI marker: 26 header bytes and 10 of data,
// the block claiming 200).
TEST_CASE("a JPEG IPTC block longer than its segment is an error before the image library sees it") {
    fs::path dir = testing::scratchDir("jpeg_iptc");
    const std::string valid = validImageBytes(dir / "valid.jpg", OIIO::TypeDesc::UINT8);
    REQUIRE(valid.size() > 4);
    REQUIRE(valid.substr(0, 2) == "\xFF\xD8");
    auto withApp13 = [&](unsigned declared) {
        std::string block = std::string("Photoshop 3.0\0", 14) + "8BIM" + std::string("\x04\x04\0\0\0\0", 6);
        block += char(declared >> 8);
        block += char(declared & 0xff);
        block += std::string("\x1c\x02\x78\x00\x05hello", 10);  // one IIM record: a caption of 5 bytes
        const size_t length = block.size() + 2;
        return valid.substr(0, 2) + "\xFF\xED" + char(length >> 8) + char(length & 0xff) + block + valid.substr(2);
    };
    const fs::path good = dir / "iptc_ok.jpg", bad = dir / "iptc_long.jpg";
    testing::writeFile(good, withApp13(10));
    testing::writeFile(bad, withApp13(200));
    auto ok = testing::runInProcess("info " + good.string());
    CHECK(ok.status == 0);  // a block that fits is read as before
    refusedEverywhere(bad, "JPEG APP13 segment at byte 2: its IPTC block claims 200 bytes, but the segment holds 10 after the block's header");
}

TEST_CASE("a missing graph file, a folder as the graph, and bad command lines are errors") {
    fs::path dir = testing::scratchDir("badcli");
    auto r = runTexbake("render " + (dir / "nope.json").string());
    CHECK(r.status == 1);
    CHECK(r.err == "texbake: error: " + (dir / "nope.json").string() + ": cannot open: No such file or directory\n");
    r = runTexbake("render " + dir.string());
    CHECK(r.status == 1);
    CHECK(r.err == "texbake: error: " + dir.string() + ": is a directory, not a graph file\n");
    r = testing::runExecutable("render");  // a real process: exit 2 as the shell sees it
    CHECK(r.status == 2);
    CHECK(r.err.rfind("texbake: error: graphs is required", 0) == 0);
    r = runTexbake("render " + testing::sourcePath("data/examples/bilerp.json") + " --res 12by4 --outdir " + dir.string());
    CHECK(r.status == 2);  // malformed by itself: a bad command line, like an unknown option
    CHECK(r.err == "texbake: error: --res: 12by4 is not WxH with positive integers, e.g. 512x512 (see texbake render --help)\n");
    CHECK(fs::is_empty(dir));
}

TEST_CASE("a graph through a pipe (a FIFO, as /dev/stdin often is) reads like a file, bounded by --limit graph-bytes") {
    // A pipe has no size to ask for: the limit must be enforced while
    // reading (the message used to claim any pipe was over 64 MiB).
    fs::path dir = testing::scratchDir("fifo");
    const std::string text = testing::slurp(testing::sourcePath("data/examples/bilerp.json"));
    auto throughFifo = [&](const std::string& options) {
        const fs::path fifo = dir / "graph.fifo";
        fs::remove(fifo);
        REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
        std::thread writer([&] {
            std::ofstream o(fifo, std::ios::binary);  // blocks until texbake opens it
            o << text;
        });
        auto r = runTexbake("validate " + options + fifo.string());
        writer.join();
        return r;
    };
    auto r = throughFifo("");
    CHECK(r.status == 0);
    CHECK(r.out.find("graph.fifo: ok (2 outputs") != std::string::npos);
    r = throughFifo("--limit graph-bytes=100 ");
    CHECK(r.status == 1);
    CHECK(r.err == "texbake: error: " + (dir / "graph.fifo").string() +
                       ": is larger than 100 bytes (--limit graph-bytes=N); not a graph file?\n");
    // A regular file over the limit says the same.
    const fs::path file = dir / "big.json";
    std::ofstream(file) << text;
    r = runTexbake("validate --limit graph-bytes=100 " + file.string());
    CHECK(r.status == 1);
    CHECK(r.err == "texbake: error: " + file.string() + ": is larger than 100 bytes (--limit graph-bytes=N); not a graph file?\n");
}

TEST_CASE("an unwritable output folder fails the run and leaves an earlier file untouched") {
    fs::path dir = testing::scratchDir("unwritable");
    fs::path g = dir / "g.json";
    testing::writeFile(g, R"({"version":1,"resolution":[8,8],"nodes":{"a":{"type":"uv"}},
        "outputs":[{"node":"a","file":"good.png"},{"node":"a","file":"missing/dir/bad.png"}]})");
    testing::writeFile(dir / "good.png", "earlier content");
    testing::writeFile(dir / "missing", "a file where the folder would go");
    auto r = runTexbake("render " + g.string());
    CHECK(r.status == 1);
    // Found before the bake (checkWritable): the folder to make would go where a file is.
    CHECK(r.err == "texbake: error: " + (dir / "missing/dir/bad.png").string() + ": cannot be written: " +
                       (dir / "missing").string() + " is not a folder\n");
    CHECK(testing::slurp(dir / "good.png") == "earlier content");
    size_t files = 0;
    for (auto it = fs::directory_iterator(dir); it != fs::directory_iterator(); ++it) ++files;
    CHECK(files == 3);  // g.json, the untouched good.png and the blocking file: no temporaries left
}

TEST_CASE("missing output folders are made with their parents, and removed again when the run fails") {
    fs::path dir = testing::scratchDir("mkdirs");
    // --outdir into a folder that does not exist yet (the docs' batch example).
    auto r = runTexbake("render " + testing::sourcePath("data/examples/bilerp.json") + " --res 8x8 --outdir " +
                        (dir / "out/variants").string());
    CHECK(r.status == 0);
    CHECK(fs::is_regular_file(dir / "out/variants/bilerp.png"));
    CHECK(fs::is_regular_file(dir / "out/variants/bilerp.exr"));
    // -o into a missing folder.
    r = runTexbake("render " + testing::sourcePath("data/examples/bilerp.json") + " --res 8x8 --node ramp -o " +
                   (dir / "o/deep/x.png").string());
    CHECK(r.status == 0);
    CHECK(fs::is_regular_file(dir / "o/deep/x.png"));
    // Variants into a missing --outdir (the docs' batch example failed so).
    r = runTexbake("render " + testing::sourcePath("data/examples/dots_bake.json") + " --res 8x8 --variants " +
                   testing::sourcePath("data/examples/dots_variants.jsonl") + " --outdir " + (dir / "v/out").string());
    CHECK(r.status == 0);
    CHECK(fs::is_regular_file(dir / "v/out/dots_seed0.png"));
    // A later output that cannot be written: the folders made for the earlier one go too.
    fs::path g = dir / "g.json";
    testing::writeFile(g, R"({"version":1,"resolution":[8,8],"nodes":{"a":{"type":"uv"}},
        "outputs":[{"node":"a","file":"new/a/good.png"},{"node":"a","file":"blocker/bad.png"}]})");
    testing::writeFile(dir / "blocker", "x");
    r = runTexbake("render " + g.string());
    CHECK(r.status == 1);
    CHECK(!fs::exists(dir / "new"));
}

TEST_CASE("render writes every example graph, and -o, --node, --set, --res work") {
    fs::path dir = testing::scratchDir("render");
    for (auto& e : fs::directory_iterator(testing::sourcePath("data/examples"))) {
        if (e.path().extension() != ".json") continue;
        auto r = runTexbake("render " + e.path().string() + " --res 64x48 --outdir " + dir.string());
        INFO(e.path().string() << ": " << r.err);
        CHECK(r.status == 0);
    }
    CHECK(fs::exists(dir / "checker_plane_none.png"));
    CHECK(fs::exists(dir / "bilerp.exr"));
    auto r = runTexbake("render " + testing::sourcePath("data/examples/bilerp.json") + " --node ramp -o " +
                        (dir / "one.tif").string() + " --set ramp.v00=[0,0,0] --res 16x16");
    CHECK(r.status == 0);
    CHECK(fs::exists(dir / "one.tif"));
    r = runTexbake("render " + testing::sourcePath("data/examples/bilerp.json") + " --set ramp.v0=1 --outdir " + dir.string());
    CHECK(r.status == 1);
    CHECK(r.err.find("/nodes/ramp/v0: unknown parameter \"v0\" for bilerp; did you mean \"v00\"?") != std::string::npos);
}

TEST_CASE("render output is bit-identical with 1 and 2 threads") {
    fs::path dir = testing::scratchDir("threads");
    std::string g = testing::sourcePath("data/examples/sphere_swatch.json");
    CHECK(runTexbake("render " + g + " --threads 1 -o " + (dir / "a.exr").string()).status == 0);
    CHECK(runTexbake("render " + g + " --threads 2 -o " + (dir / "b.exr").string()).status == 0);
    CHECK(testing::slurp(dir / "a.exr") == testing::slurp(dir / "b.exr"));
    CHECK(testing::slurp(dir / "a.exr").size() > 1000);
}

TEST_CASE("probe prints the value and the whole differential geometry as JSON") {
    auto r = runTexbake("probe " + testing::sourcePath("data/examples/checker_plane_closedform.json") +
                        " --node checks --pixel 100,300");
    REQUIRE(r.status == 0);
    auto j = nlohmann::json::parse(r.out);
    for (const char* k : {"value", "hit", "coverage", "p", "n", "u", "v", "dpdu", "dpdv", "dpdx", "dpdy", "dudx", "dudy", "dvdx",
                          "dvdy", "mappings"})
        CHECK_MESSAGE(j.contains(k), k);
    CHECK(j["hit"] == true);
    CHECK(j["value"].size() == 3);
    // The plane is z = 0 with n = +z.
    CHECK(j["p"][2].get<double>() == 0.0);
    CHECK(j["n"][2].get<double>() == 1.0);
    // Baking: at (u, v) the bake grid's differentials are 1/W and −1/H.
    r = runTexbake("probe " + testing::sourcePath("data/examples/dots_bake.json") + " --node dots --uv 0.25,0.5");
    REQUIRE(r.status == 0);
    j = nlohmann::json::parse(r.out);
    CHECK(j["dudx"].get<double>() == doctest::Approx(1.0 / 512));
    CHECK(j["dvdy"].get<double>() == doctest::Approx(-1.0 / 512));
    CHECK(j["mappings"]["/nodes/dots/mapping"]["dsdx"].get<double>() == doctest::Approx(10.0 / 512));
}

TEST_CASE("nodes lists every registered type with its parameters") {
    auto r = runTexbake("nodes --json");
    REQUIRE(r.status == 0);
    auto j = nlohmann::json::parse(r.out);
    std::vector<std::string> names;
    for (auto& t : j) names.push_back(t["name"]);
    for (const char* n : {"uv", "spherical", "cylindrical", "planar", "solid", "constant", "scale", "mix", "bilerp",
                          "checkerboard", "dots"})
        CHECK_MESSAGE(std::find(names.begin(), names.end(), n) != names.end(), n);
    r = runTexbake("nodes checkerbord");
    CHECK(r.status == 1);
    CHECK(r.err == "texbake: error: nodes checkerbord: unknown node type; did you mean \"checkerboard\"?\n");
}

TEST_CASE("an output may never overwrite one of the graph's input images, and huge bakes are refused up front") {
    fs::path dir = testing::scratchDir("overwrite");
    fs::copy_file(testing::sourcePath("data/images/checker.png"), dir / "in.png");
    testing::writeFile(dir / "g.json", R"({"version":1,"resolution":[8,8],"nodes":{"a":{"type":"image","filename":"in.png"}},"outputs":[{"node":"a","file":"in.png"}]})");
    std::string before = testing::slurp(dir / "in.png");
    auto r = runTexbake("render " + (dir / "g.json").string());
    CHECK(r.status == 1);
    CHECK(r.err == "texbake: error: " + (dir / "g.json").string() + ": /outputs/0/file: would overwrite " +
                       (dir / "in.png").string() + ", an image the graph reads\n");
    r = runTexbake("render " + (dir / "g.json").string() + " -o " + (dir / "in.png").string());
    CHECK(r.status == 1);
    CHECK(r.err.find("would overwrite") != std::string::npos);
    CHECK(testing::slurp(dir / "in.png") == before);
    r = runTexbake("render " + (dir / "g.json").string() + " --res 100000x100000 -o " + (dir / "big.png").string());
    CHECK(r.status == 1);
    CHECK(r.err == "texbake: error: resolution 100000x100000: 10000000000 pixels is over the limit of 268435456 "
                   "(--max-pixels; the outputs would take 28610 MiB)\n");
    CHECK(!fs::exists(dir / "big.png"));
}

TEST_CASE("fuzzer regressions give their documented error") {
    // Each file under tests/fuzz/regressions/ once crashed or tripped a
    // sanitizer; now it must be an ordinary, located error.
    const std::pair<const char*, const char*> cases[] = {
        {"int_overflow_seed.json",
         "/nodes/seed1/seed: 8.888888888888889e+32 is out of range (integers must be within ±2147483647)"},
    };
    for (auto& c : cases) {
        const std::string file = c.first, message = c.second;
        std::string path = testing::sourcePath("tests/fuzz/regressions/" + file);
        auto r = runTexbake("validate " + path);
        INFO(file);
        CHECK(r.status == 1);
        CHECK(r.err == "texbake: error: " + path + ": " + message + "\n");
    }
}

TEST_CASE("an interrupted bake (SIGINT, SIGTERM) leaves no temporaries and earlier files untouched") {
    fs::path dir = testing::scratchDir("interrupt");
    testing::writeFile(dir / "g.json", R"({"version": 1, "resolution": [5000, 5000],
        "nodes": {"f": {"type": "fbm", "aamode": "none", "mapping": {"type": "mapping", "kind": "solid", "transform": [{"scale": 9}]}}},
        "outputs": [{"node": "f", "file": "out.png"}, {"node": "f", "file": "out.exr"}]})");
    // A shell's background job starts with SIGINT ignored until texbake
    // installs its handler, and start-up takes longer on a loaded machine: the
    // signal is sent every 0.2 s until the process ends, which the first one
    // after the handler is in place does, long before the 25-megapixel bake
    // can finish.
    for (const char* sig : {"INT", "TERM"}) {
        testing::writeFile(dir / "out.png", "earlier content");
        std::string cmd = "cd " + dir.string() + " && (" + TEXBAKE_EXE + " render g.json --threads 1 & pid=$!; sleep 0.3; " +
                          "while kill -0 $pid 2>/dev/null; do kill -" + sig + " $pid 2>/dev/null; sleep 0.2; done; " +
                          "wait $pid; echo $? > status)";
        REQUIRE(std::system(cmd.c_str()) == 0);
        int status = std::stoi(testing::slurp(dir / "status"));
        const std::string signame = std::string("SIG") + sig;
        INFO(signame);
        CHECK(status == 128 + (std::string(sig) == "INT" ? 2 : 15));  // ended by the signal
        CHECK(testing::slurp(dir / "out.png") == "earlier content");
        CHECK(!fs::exists(dir / "out.exr"));
        for (auto& e : fs::directory_iterator(dir)) CHECK(e.path().filename().string().find(".texbake-") == std::string::npos);
    }
}

// The zlib level changes the file, never the pixels: level 0 stores the
// image uncompressed (larger than W·H·3 bytes), 9 compresses a smooth fbm
// well below level 0; the decoded pixels are the same.
TEST_CASE("the PNG compression level changes the file size, never the pixels") {
    fs::path dir = testing::scratchDir("compression");
    fs::path g = dir / "graph.json";
    testing::writeFile(g, R"({"version": 1, "resolution": [128, 96], "nodes": {"f": {"type": "fbm"},
        "c": {"type": "mix", "tex1": [0.1, 0.2, 0.3], "tex2": [0.9, 0.8, 0.5], "amount": "f"}},
        "outputs": [{"node": "c", "file": "a.png", "compression": 0}]})");
    auto a = runTexbake("render " + g.string());
    REQUIRE(a.status == 0);
    auto b = runTexbake("render " + g.string() + " --compression 9 -o " + (dir / "b.png").string());
    REQUIRE(b.status == 0);
    auto c = runTexbake("render " + g.string() + " --compression 10 -o " + (dir / "c.png").string());
    CHECK(c.status != 0);
    CHECK(!fs::exists(dir / "c.png"));
    // -o to a format without a zlib level drops the graph's PNG option instead of failing.
    CHECK(runTexbake("render " + g.string() + " -o " + (dir / "d.exr").string()).status == 0);
    CHECK(fs::exists(dir / "d.exr"));
    const auto sizeA = fs::file_size(dir / "a.png"), sizeB = fs::file_size(dir / "b.png");
    CHECK(sizeA > 128u * 96u * 3u);
    CHECK(sizeB < sizeA / 2);
    auto d = runTexbake("diff " + (dir / "a.png").string() + " " + (dir / "b.png").string() + " --fail 0 --warn 0");
    CHECK(d.status == 0);
}

namespace {
/// The first sample of an image file as float, and its stored type.
std::pair<float, OIIO::TypeDesc> firstSample(const fs::path& p) {
    auto in = OIIO::ImageInput::open(p.string());
    REQUIRE(in);
    const OIIO::ImageSpec& spec = in->spec();
    std::vector<float> v(size_t(spec.width) * spec.height * spec.nchannels);
    REQUIRE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, v.data()));
    return {v[0], spec.format};
}
}  // namespace

TEST_CASE("-o keeps the output's dtype, encoding and compression where the format holds them, --dtype/--encoding override") {
    fs::path dir = testing::scratchDir("retarget");
    fs::path g = dir / "g.json";
    testing::writeFile(g, R"({"version":1,"resolution":[64,64],"nodes":{"height":{"type":"constant","value":0.507},
        "ramp":{"type":"uv"}},
        "outputs":[{"node":"height","file":"h.png","dtype":"uint16","encoding":"linear"},
                   {"node":"ramp","file":"r.png","compression":0}]})");
    auto run = [&](const std::string& args) { return runTexbake("render " + g.string() + " " + args); };
    // The issue's case: a uint16 linear height through --node -o stayed 8-bit sRGB (0.507 became 0.741).
    REQUIRE(run("--node height -o " + (dir / "h16.png").string()).status == 0);
    auto [v, t] = firstSample(dir / "h16.png");
    CHECK(t == OIIO::TypeDesc::UINT16);
    CHECK(std::abs(v - 0.507f) <= 0.5f / 65535 + 1e-6f);  // linear: the value itself, to half a step
    // EXR cannot hold uint16: its default (half) instead, still linear.
    REQUIRE(run("--node height -o " + (dir / "h.exr").string()).status == 0);
    std::tie(v, t) = firstSample(dir / "h.exr");
    CHECK(t == OIIO::TypeDesc::HALF);
    CHECK(std::abs(v - 0.507f) < 1e-3f);
    // --encoding srgb: 1.055·0.507^(1/2.4) − 0.055 = 0.73996 (IEC 61966-2-1), in uint16.
    REQUIRE(run("--node height -o " + (dir / "hs.png").string() + " --encoding srgb").status == 0);
    std::tie(v, t) = firstSample(dir / "hs.png");
    CHECK(t == OIIO::TypeDesc::UINT16);
    CHECK(std::abs(v - 0.73996f) < 2e-5f);
    // --dtype picks the type; one the format cannot hold names both, and writes nothing.
    REQUIRE(run("--node height -o " + (dir / "hf.exr").string() + " --dtype float").status == 0);
    CHECK(firstSample(dir / "hf.exr").second == OIIO::TypeDesc::FLOAT);
    auto r = run("--node height -o " + (dir / "bad.png").string() + " --dtype half");
    CHECK(r.status == 1);
    CHECK(r.err == "texbake: error: " + g.string() + ": --dtype half: " + (dir / "bad.png").string() +
                       ": .png files cannot hold half (choices: uint8, uint16)\n");
    CHECK(!fs::exists(dir / "bad.png"));
    // The graph's compression 0 stays with -o: stored, not deflated (64×64×3 bytes at least).
    REQUIRE(run("--node ramp -o " + (dir / "stored.png").string()).status == 0);
    CHECK(fs::file_size(dir / "stored.png") >= 64 * 64 * 3);
    REQUIRE(run("--node ramp -o " + (dir / "deflated.png").string() + " --compression 9").status == 0);
    CHECK(fs::file_size(dir / "deflated.png") * 4 < fs::file_size(dir / "stored.png"));
}

TEST_CASE("a misspelt command names the nearest one, options that would do nothing are errors (exit 2)") {
    auto r = runTexbake("rendr x.json");
    CHECK(r.status == 2);
    CHECK(r.err == "texbake: error: unknown command \"rendr\"; did you mean \"render\"?\n");
    r = runTexbake("frobnicate");
    CHECK(r.status == 2);
    CHECK(r.err == "texbake: error: unknown command \"frobnicate\" (see texbake --help)\n");
    const std::string g = testing::sourcePath("data/examples/bilerp.json");
    fs::path dir = testing::scratchDir("useless_options");
    for (const auto& c : {std::pair<std::string, std::string>{"--spp 4", "--spp requires --reference"},
                          {"--json", "--json requires --stats"},
                          {"--name x.png -o y.png", "--output excludes --name"}}) {
        INFO(c.first);
        r = runTexbake("render " + g + " --outdir " + dir.string() + " " + c.first);
        CHECK(r.status == 2);
        CHECK(r.err == "texbake: error: " + c.second + " (see texbake render --help)\n");
    }
    // Values malformed by themselves are bad command lines too (exit 2),
    // refused before the graph is read; --threads 0 means every core.
    for (const auto& c : {std::pair<std::string, std::string>{"--res 0x0", "--res: 0x0 is not WxH"},
                          {"--res 64x-1", "--res: 64x-1 is not WxH"},
                          {"--threads -1", "--threads: Value -1 not in range 0 to 1024"},
                          {"--spp 0 --reference", "--spp: Value 0 not in range 1 to 65536"},
                          {"--tile 2/2", "--tile: 2/2 is not K/N with 0 <= K < N"},
                          {"--region 5,5,5,9", "--region: 5,5,5,9 is not X0,Y0,X1,Y1"},
                          {"--compression 10", "--compression: Value 10 not in range 0 to 9"}}) {
        INFO(c.first);
        r = runTexbake("render " + g + " --outdir " + dir.string() + " " + c.first);
        CHECK(r.status == 2);
        CHECK(r.err.rfind("texbake: error: " + c.second, 0) == 0);
    }
    CHECK(runTexbake("sheet -o " + (dir / "s.png").string() + " --cell 0x10 " + g).status == 2);
    CHECK(fs::is_empty(dir));
    CHECK(runTexbake("render " + g + " --outdir " + dir.string() + " --threads 0 --quiet").status == 0);
    // A type that is no edit away names the types that start with it, or all.
    r = runTexbake("nodes gradient");
    CHECK(r.status == 1);
    CHECK(r.err.rfind("texbake: error: nodes gradient: unknown node type (types: ", 0) == 0);
    r = runTexbake("nodes normal");
    CHECK(r.err == "texbake: error: nodes normal: unknown node type; did you mean \"normalmap\"?\n");
    r = runTexbake("nodes check");
    CHECK(r.err == "texbake: error: nodes check: unknown node type; did you mean \"checkerboard\"?\n");
}

TEST_CASE("--set: a value that starts like JSON but is not says so and shows it, bare words stay strings") {
    const std::string g = testing::sourcePath("data/examples/checker_plane_none.json");
    auto r = runTexbake("validate " + g + " --set checks.tex1=[1,0");
    CHECK(r.status == 2);  // malformed by itself: a bad command line, found before the graph is read
    // Before: "/nodes/checks/tex1: no node named "[1,0"" (the text was taken as a node name).
    CHECK(r.err.rfind("texbake: error: --set: checks.tex1=[1,0: the value [1,0 is not valid JSON: syntax error", 0) == 0);
    CHECK(runTexbake("validate " + g + " --set checks.aamode=closedform").status == 0);
    CHECK(runTexbake("validate " + g + " --set checks.tex1=[1,0,0]").status == 0);
}

TEST_CASE("--set outputs.N.KEY overrides an output's keys, checked like the file's") {
    fs::path dir = testing::scratchDir("set_outputs");
    const std::string g = testing::sourcePath("data/examples/windy_plane.json");  // one uint8 sRGB PNG output
    auto r = runTexbake("render " + g + " --outdir " + dir.string() +
                        " --set outputs.0.dtype=uint16 --set outputs.0.encoding=linear --set outputs.0.file=w16.png");
    REQUIRE(r.status == 0);
    auto in = OIIO::ImageInput::open((dir / "w16.png").string());
    REQUIRE(in);
    CHECK(in->spec().format == OIIO::TypeDesc::UINT16);
    CHECK(in->spec().get_string_attribute("oiio:ColorSpace") == "Linear");
    in->close();
    // Provenance records the override like any other.
    auto info = nlohmann::json::parse(runTexbake("info --json " + (dir / "w16.png").string()).out);
    CHECK(info[0]["texbake"]["overrides"][0] == "outputs.0.dtype=uint16");
    r = runTexbake("validate " + g + " --set outputs.1.dtype=uint16");
    CHECK(r.status == 1);
    CHECK(r.err == "texbake: error: --set outputs.1.dtype=uint16: the graph has 1 output (outputs.0 to outputs.0)\n");
    r = runTexbake("validate " + g + " --set outputs.0.dtyp=uint16");
    CHECK(r.err == "texbake: error: " + g + ": /outputs/0/dtyp: unknown key \"dtyp\" in an output; did you mean \"dtype\"?\n");
    r = runTexbake("validate " + g + " --set outputs.0.dtype=half");
    CHECK(r.err == "texbake: error: " + g + ": /outputs/0/dtype: .png files cannot hold half (choices: uint8, uint16)\n");
}

TEST_CASE("two outputs or two variant lines naming one file are errors before anything is written") {
    fs::path dir = testing::scratchDir("dup_dest");
    fs::path g = dir / "g.json";
    testing::writeFile(g, R"({"version":1,"resolution":[4,4],"nodes":{"m":{"type":"mapping","kind":"uv"},
        "u":{"type":"uv","mapping":"m"}},"outputs":[{"node":"u","file":"x.png"},{"node":"u","file":"./x.png"}]})");
    auto r = runTexbake("render " + g.string());
    CHECK(r.status == 1);
    CHECK(r.err == "texbake: error: " + g.string() + ": /outputs/1/file: \"./x.png\" is also written by /outputs/0\n");
    fs::path h = dir / "h.json";
    testing::writeFile(h, R"({"version":1,"resolution":[4,4],"nodes":{"m":{"type":"mapping","kind":"uv"},
        "u":{"type":"uv","mapping":"m"}},"outputs":[{"node":"u","file":"y.png"}]})");
    fs::path v = dir / "v.jsonl";
    // Before: the second line silently replaced the first line's same.png.
    testing::writeFile(v, "{\"m.vscale\": 1, \"name\": \"same\"}\n{\"m.vscale\": 2, \"name\": \"other\"}\n"
                          "{\"m.vscale\": 3, \"name\": \"same\"}\n");
    r = runTexbake("render " + h.string() + " --variants " + v.string());
    CHECK(r.status == 1);
    CHECK(r.err.find("texbake: error: " + v.string() + ":3: writes " + (dir / "same.png").string() + ", as " +
                     v.string() + ":1 does") == 0);
    size_t files = 0;
    for (auto it = fs::directory_iterator(dir); it != fs::directory_iterator(); ++it) ++files;
    CHECK(files == 3);  // the graphs and the variants file: nothing baked
}

TEST_CASE("an integer output that clips says how much and the range, --quiet silences it, --stats --json has min/max") {
    fs::path dir = testing::scratchDir("clipping");
    fs::path g = dir / "g.json";
    testing::writeFile(g, R"({"version":1,"resolution":[64,64],"nodes":{"h":{"type":"fbm",
        "mapping":{"type":"mapping","kind":"solid","transform":[{"scale":4}]}}},
        "outputs":[{"node":"h","file":"h.png","dtype":"uint16","encoding":"linear"},{"node":"h","file":"h.exr","dtype":"float"}]})");
    auto r = runTexbake("render " + g.string());
    REQUIRE(r.status == 0);
    // The expected fraction, independently: count the float file's values outside [0, 1].
    auto in = OIIO::ImageInput::open((dir / "h.exr").string());
    REQUIRE(in);
    std::vector<float> v(64 * 64);
    REQUIRE(in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, v.data()));
    size_t outside = 0;
    float lo = v[0], hi = v[0];
    for (float x : v) {
        outside += x < 0 || x > 1;
        lo = std::min(lo, x);
        hi = std::max(hi, x);
    }
    REQUIRE(outside > 0);
    char want[256];
    std::snprintf(want, sizeof want,
                  "texbake: warning: %s: %.3g%% of the values were clipped to [0, 1] (they range from %.4g to %.4g); ",
                  (dir / "h.png").string().c_str(), 100.0 * outside / v.size(), lo, hi);
    CHECK(r.err.rfind(want, 0) == 0);
    CHECK(r.err.find("h.exr") == std::string::npos);  // float files hold any value: no warning
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);  // one line per clipping output
    r = runTexbake("render " + g.string() + " --quiet");
    CHECK(r.status == 0);
    CHECK(r.err.empty());
    r = runTexbake("render " + g.string() + " --quiet --stats --json");
    REQUIRE(r.status == 0);
    auto j = nlohmann::json::parse(r.out);
    REQUIRE(j["ranges"].size() == 2);
    CHECK(j["ranges"][0]["min"].get<float>() == lo);
    CHECK(j["ranges"][0]["max"].get<float>() == hi);
    CHECK(j["ranges"][0]["clipped_fraction"].get<double>() == doctest::Approx(double(outside) / v.size()));
    CHECK(j["ranges"][1]["clipped_fraction"].get<double>() == 0.0);
}

TEST_CASE("--stats profiles the bake: geometry, each node the outputs reach in evaluation order, encode, within evaluate") {
    // Expected values are properties: a node the outputs reach is listed
    // once, its inputs before it (the program's dependency order); a constant
    // (filled once, not per batch) is not; every part is a share of the
    // threads' evaluate time, so their sum is at most threads × evaluate.
    fs::path dir = testing::scratchDir("profile");
    fs::path g = dir / "g.json";
    testing::writeFile(g, R"({"version": 1, "resolution": [96, 64],
        "camera": {"type": "perspective", "eye": [0, 0, 1], "look_at": [0, 8, 0.3], "up": [0, 0, 1], "fov": 50},
        "nodes": {"k": {"type": "constant", "value": 0.25},
                  "f": {"type": "fbm", "octaves": 6, "mapping": {"type": "mapping", "kind": "solid"}},
                  "c": {"type": "checkerboard", "tex1": "f", "tex2": "k", "aamode": "closedform"},
                  "unused": {"type": "fbm"}},
        "outputs": [{"node": "c", "file": "c.exr", "dtype": "float"}]})");
    for (const char* threads : {"1", "2"}) {
        INFO("threads " << threads);
        auto r = runTexbake("render " + g.string() + " --outdir " + dir.string() + " --threads " + threads +
                            " --stats --json");
        REQUIRE(r.status == 0);
        auto j = nlohmann::ordered_json::parse(r.out);
        REQUIRE(j["nodes_thread_s"].is_object());
        std::vector<std::string> names;
        double parts = j["geometry_thread_s"].get<double>() + j["encode_thread_s"].get<double>();
        for (auto& [name, secs] : j["nodes_thread_s"].items()) {
            names.push_back(name);
            CHECK(secs.get<double>() >= 0);
            parts += secs.get<double>();
        }
        CHECK(names == std::vector<std::string>{"/nodes/f", "/nodes/c"});
        CHECK(j["geometry_thread_s"].get<double>() > 0);
        CHECK(parts <= j["evaluate_s"].get<double>() * j["threads"].get<int>() * 1.02 + 1e-4);
    }
    // The text form names the same parts.
    auto r = runTexbake("render " + g.string() + " --outdir " + dir.string() + " --stats");
    REQUIRE(r.status == 0);
    CHECK(r.out.find("  geometry ") != std::string::npos);
    CHECK(r.out.find("s  /nodes/f\n") != std::string::npos);
    CHECK(r.out.find("s  /nodes/c\n") != std::string::npos);
    CHECK(r.out.find("/nodes/k") == std::string::npos);
}

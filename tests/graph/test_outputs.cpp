// Engine outputs: packed channels, layered EXR and MIP-mapped textures.
// Where the expected values come from: each packed or layered channel must
// equal a separate render of the node it names (the node's own output, baked
// on its own, is the independent reference: packing only moves values); the
// sRGB curve is IEC 61966-2-1's; a MIP-mapped texture is checked against
// OpenImageIO's own reader and TextureSystem, and against a copy made by
// OpenImageIO's `maketx` from the plain bake.

#include <doctest/doctest.h>

#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "helpers.h"

namespace {

namespace fs = std::filesystem;

/// Three float nodes and an RGB node, on a plane seen from above.
const char* kNodes = R"("nodes": {
    "h": {"type": "fbm", "mapping": {"type": "mapping", "kind": "solid", "transform": [{"scale": 4}]},
          "period": [4, 4, 0], "octaves": 5},
    "ao": {"type": "remap", "tex": "h", "in": [-0.6, 0.6], "out": [0.2, 1]},
    "rough": {"type": "remap", "tex": "h", "in": [-0.6, 0.6], "out": [0.9, 0.3]},
    "col": {"type": "ramp", "tex": "ao", "stops": [[0, [0.1, 0.3, 0.9]], [1, [0.9, 0.6, 0.1]]]},
    "n": {"type": "normalmap", "height": "ao", "strength": 0.3}
  })";

std::string graphWith(const std::string& outputs, int w = 48, int h = 40) {
    return R"({"version": 1, "resolution": [)" + std::to_string(w) + ", " + std::to_string(h) + "], " + kNodes +
           R"(, "outputs": )" + outputs + "}";
}

struct Read {
    int width = 0, height = 0;
    std::vector<std::string> names;
    std::vector<float> values;  ///< as float, interleaved
    OIIO::ImageSpec spec;
};

/// Reads a file as stored: the fourth channel unassociated (not multiplied in).
Read readBack(const fs::path& file) {
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(file.string(), &config);
    REQUIRE_MESSAGE(in, OIIO::geterror());
    Read r;
    r.spec = in->spec();
    r.width = r.spec.width;
    r.height = r.spec.height;
    r.names = r.spec.channelnames;
    r.values.resize(size_t(r.width) * r.height * r.spec.nchannels);
    REQUIRE(in->read_image(0, 0, 0, r.spec.nchannels, OIIO::TypeDesc::FLOAT, r.values.data()));
    return r;
}

/// Channel `name` of a read image.
std::vector<float> channel(const Read& r, const std::string& name) {
    int c = -1;
    for (size_t i = 0; i < r.names.size(); ++i)
        if (r.names[i] == name) c = int(i);
    REQUIRE_MESSAGE(c >= 0, "no channel " << name);
    std::vector<float> v;
    for (size_t i = 0; i < r.values.size(); i += r.names.size()) v.push_back(r.values[i + size_t(c)]);
    return v;
}

/// texbake render GRAPH into DIR; the command must succeed.
void render(const fs::path& dir, const std::string& graph, const std::string& extra = "") {
    testing::writeFile(dir / "g.json", graph);
    auto r = testing::runInProcess("render " + (dir / "g.json").string() + " --outdir " + dir.string() + extra);
    REQUIRE_MESSAGE(r.status == 0, r.err);
}

/// NODE rendered alone to FILE (same graph, same resolution), read back.
Read alone(const fs::path& dir, const std::string& node, const std::string& file, const std::string& options = "") {
    testing::writeFile(dir / "alone.json", graphWith(R"([{"node": "h", "file": "unused.exr"}])"));
    auto r = testing::runInProcess("render " + (dir / "alone.json").string() + " --node " + node + " -o " +
                                   (dir / file).string() + options);
    REQUIRE_MESSAGE(r.status == 0, r.err);
    return readBack(dir / file);
}

std::string errorOf(const std::string& outputs) {
    auto dir = testing::scratchDir("outputs_err");
    testing::writeFile(dir / "g.json", graphWith(outputs));
    auto r = testing::runInProcess("render " + (dir / "g.json").string() + " --outdir " + dir.string());
    CHECK(r.status != 0);
    int files = 0;
    for (auto& e : fs::directory_iterator(dir)) files += e.path().filename() != "g.json";
    CHECK_MESSAGE(files == 0, "a failed render wrote files");
    return r.err;
}

}  // namespace

TEST_CASE("packed channels: R, G, B, A hold the named nodes' values, bit for bit in float, by position in PNG") {
    auto dir = testing::scratchDir("packed");
    render(dir, graphWith(R"([
        {"channels": ["ao", "rough", "col.b", {"node": "n.r", "name": "A"}], "file": "orm.exr", "dtype": "float"},
        {"channels": ["ao", "rough", "col.g", "n.g"], "file": "orm.png"},
        {"channels": ["ao", "col.r", "rough"], "file": "orm.tif", "dtype": "uint16"},
        {"channels": [{"node": "ao", "name": "occlusion"}, {"node": "col.r", "name": "red"}], "file": "named.exr"}])"));
    const Read exr = readBack(dir / "orm.exr");
    CHECK(exr.names == std::vector<std::string>{"R", "G", "B", "A"});
    const Read ao = alone(dir, "ao", "ao.exr", " --dtype float"), rough = alone(dir, "rough", "rough.exr", " --dtype float");
    const Read col = alone(dir, "col", "col.exr", " --dtype float"), n = alone(dir, "n", "n.exr", " --dtype float");
    CHECK(channel(exr, "R") == channel(ao, "Y"));
    CHECK(channel(exr, "G") == channel(rough, "Y"));
    CHECK(channel(exr, "B") == channel(col, "B"));
    CHECK(channel(exr, "A") == channel(n, "R"));

    // PNG: linear by default (packed maps are data), alpha stored as is (not
    // premultiplied into R, G, B), each channel the node's own 8-bit value.
    const Read png = readBack(dir / "orm.png");
    CHECK(png.names == std::vector<std::string>{"R", "G", "B", "A"});
    CHECK(png.spec.get_string_attribute("oiio:ColorSpace") == "Linear");
    const Read ao8 = alone(dir, "ao", "ao.png", " --encoding linear"), n8 = alone(dir, "n", "n.png", " --encoding linear");
    const Read col8 = alone(dir, "col", "col.png", " --encoding linear");
    CHECK(channel(png, "R") == channel(ao8, "Y"));
    CHECK(channel(png, "B") == channel(col8, "G"));
    CHECK(channel(png, "A") == channel(n8, "G"));

    const Read tif = readBack(dir / "orm.tif");
    CHECK(tif.names.size() == 3);
    CHECK(tif.spec.format == OIIO::TypeDesc::UINT16);
    const Read col16 = alone(dir, "col", "col.tif", " --dtype uint16 --encoding linear");
    CHECK(channel(tif, "G") == channel(col16, "R"));

    // EXR keeps any names (OpenEXR stores them sorted; OIIO's reader puts
    // colour-like names first, so only the set is compared).
    const Read named = readBack(dir / "named.exr");
    std::vector<std::string> sortedNames = named.names;
    std::sort(sortedNames.begin(), sortedNames.end());
    CHECK(sortedNames == std::vector<std::string>{"occlusion", "red"});
    const Read aoHalf = alone(dir, "ao", "ao_half.exr");
    CHECK(channel(named, "occlusion") == channel(aoHalf, "Y"));
}

TEST_CASE("packed channels with sRGB: colour channels follow the sRGB curve, alpha stays linear") {
    auto dir = testing::scratchDir("packed_srgb");
    render(dir, R"({"version": 1, "resolution": [2, 2],
        "nodes": {"half": {"type": "constant", "value": 0.5}, "quarter": {"type": "constant", "value": 0.25}},
        "outputs": [{"channels": ["half", "quarter", "half", "half"], "file": "c.png", "encoding": "sRGB"}]})");
    const Read r = readBack(dir / "c.png");
    // IEC 61966-2-1: 1.055·0.5^(1/2.4) − 0.055 = 0.735357 → 188/255; 0.25 → 0.537099 → 137.
    CHECK(std::lround(channel(r, "R")[0] * 255) == 188);
    CHECK(std::lround(channel(r, "G")[0] * 255) == 137);
    CHECK(std::lround(channel(r, "A")[0] * 255) == 128);  // 0.5 linear
}

TEST_CASE("layered EXR: LAYER.Y for a float node, LAYER.R/G/B for an RGB node, each layer in its own dtype") {
    auto dir = testing::scratchDir("layers");
    render(dir, graphWith(R"([{"layers": {"height": "h", "normal": {"node": "n", "dtype": "float"}, "albedo": "col",
                                          "green": "col.g"}, "file": "look.exr"}])"));
    const Read r = readBack(dir / "look.exr");
    std::vector<std::string> names = r.names;
    std::sort(names.begin(), names.end());
    CHECK(names == std::vector<std::string>{"albedo.B", "albedo.G", "albedo.R", "green.Y", "height.Y", "normal.B",
                                            "normal.G", "normal.R"});
    for (size_t c = 0; c < r.names.size(); ++c) {
        const bool isFloat = r.names[c].rfind("normal.", 0) == 0;
        INFO(r.names[c]);
        CHECK(r.spec.channelformat(int(c)) == (isFloat ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::HALF));
    }
    const Read nf = alone(dir, "n", "n.exr", " --dtype float"), hh = alone(dir, "h", "h.exr", " --dtype half");
    const Read ch = alone(dir, "col", "col.exr", " --dtype half");
    CHECK(channel(r, "normal.R") == channel(nf, "R"));
    CHECK(channel(r, "normal.G") == channel(nf, "G"));
    CHECK(channel(r, "normal.B") == channel(nf, "B"));
    CHECK(channel(r, "height.Y") == channel(hh, "Y"));
    CHECK(channel(r, "albedo.G") == channel(ch, "G"));
    CHECK(channel(r, "green.Y") == channel(ch, "G"));

    // --dtype applies to every layer.
    auto dir2 = testing::scratchDir("layers_dtype");
    render(dir2, graphWith(R"([{"layers": {"normal": {"node": "n", "dtype": "float"}, "height": "h"}, "file": "l.exr"}])"),
           " --dtype half");
    const Read all = readBack(dir2 / "l.exr");
    for (int c = 0; c < all.spec.nchannels; ++c) CHECK(all.spec.channelformat(c) == OIIO::TypeDesc::HALF);
}

TEST_CASE("packed and layered outputs: every malformed one is refused at its JSON path, nothing written") {
    auto has = [](const std::string& err, const std::string& part) {
        INFO(err);
        CHECK(err.find(part) != std::string::npos);
    };
    has(errorOf(R"([{"channels": ["col", "ao"], "file": "x.png"}])"),
        "/outputs/0/channels/0: \"col\" is RGB: name one of its channels (col.r, col.g or col.b)");
    has(errorOf(R"([{"channels": ["ao.g"], "file": "x.png"}])"), "\"ao\" is a float node: it has no channel .g");
    has(errorOf(R"([{"channels": ["ao", "ao", "ao", "ao", "ao"], "file": "x.exr"}])"),
        "/outputs/0/channels: expected an array of 1 to 4 channels");
    has(errorOf(R"([{"channels": ["ao", "ao", "ao", "ao"], "file": "x.jpg"}])"), ".jpg files hold grey or RGB, no alpha, not 4");
    has(errorOf(R"([{"channels": ["ao", "ao"], "file": "x.hdr"}])"), ".hdr files hold exactly three channels (RGB)");
    has(errorOf(R"([{"channels": [{"node": "ao", "name": "occ"}], "file": "x.png"}])"),
        "/outputs/0/channels/0/name: .png files name their channels by position (Y); other names need .exr");
    has(errorOf(R"([{"channels": [{"node": "ao", "name": "x"}, {"node": "ao", "name": "x"}], "file": "x.exr"}])"),
        "/outputs/0/channels/1: two channels are named \"x\"");
    has(errorOf(R"([{"channels": ["nope"], "file": "x.png"}])"), "/outputs/0/channels/0: no node named \"nope\"");
    has(errorOf(R"([{"channels": ["col.q"], "file": "x.png"}])"), "no node named \"col.q\"");
    has(errorOf(R"([{"node": "ao", "channels": ["ao"], "file": "x.png"}])"),
        "/outputs/0: an output gives one of \"node\", \"channels\" or \"layers\", not several");
    has(errorOf(R"([{"layers": {"h": "h"}, "file": "x.png"}])"), "/outputs/0/layers: layers are an OpenEXR feature");
    has(errorOf(R"([{"layers": {"a.b": "h"}, "file": "x.exr"}])"), "/outputs/0/layers/a.b: a layer name is letters");
    has(errorOf(R"([{"layers": {}, "file": "x.exr"}])"), "/outputs/0/layers: expected an object of layers");
    has(errorOf(R"([{"layers": {"h": {"node": "h", "dtype": "uint8"}}, "file": "x.exr"}])"),
        "/outputs/0/layers/h/dtype: .exr files cannot hold uint8 (choices: half, float)");
    has(errorOf(R"([{"layers": {"h": {"tex": "h"}}, "file": "x.exr"}])"), "/outputs/0/layers/h/tex: unknown key");
    has(errorOf(R"([{"node": "h", "file": "x.png", "mipmap": true}])"),
        "/outputs/0/mipmap: .png files cannot hold MIP levels (use .tx, .exr or .tif)");
    has(errorOf(R"([{"node": "h", "file": "x.tx", "mipmap": false}])"), "/outputs/0/mipmap: .tx files are always MIP-mapped");
    has(errorOf(R"([{"node": "h", "file": "x.exr", "wrap": "periodic"}])"),
        "/outputs/0/wrap: wrap is recorded in MIP-mapped textures only");
    has(errorOf(R"([{"node": "h", "file": "x.tx", "wrap": "repeat"}])"),
        "/outputs/0/wrap: expected \"periodic\", \"clamp\", \"black\" or \"mirror\", got the string \"repeat\"");
}

namespace {

/// The MIP levels of a file as OpenImageIO's reader reports them, and
/// whether every level is tiled.
std::vector<std::pair<int, int>> mipLevels(const fs::path& file, bool& tiled, std::string& wrap) {
    auto in = OIIO::ImageInput::open(file.string());
    REQUIRE(in);
    std::vector<std::pair<int, int>> levels;
    tiled = true;
    wrap = in->spec().get_string_attribute("wrapmodes");
    // TIFF holds them as subimages, OpenEXR as MIP levels of subimage 0.
    for (int sub = 0, mip = 0;;) {
        OIIO::ImageSpec s;
        if (in->seek_subimage(sub, mip)) s = in->spec();
        else break;
        levels.push_back({s.width, s.height});
        tiled = tiled && s.tile_width > 0;
        if (in->seek_subimage(sub, mip + 1)) ++mip;
        else ++sub, mip = 0;
    }
    return levels;
}

}  // namespace

TEST_CASE(".tx and mipmap: tiled, every MIP level to 1x1, the wrap recorded, the same bytes every run") {
    auto dir = testing::scratchDir("tx");
    render(dir, graphWith(R"([{"node": "ao", "file": "ao.tx", "dtype": "uint16", "encoding": "linear"},
                              {"node": "col", "file": "col.exr", "mipmap": true, "wrap": "mirror"},
                              {"node": "col", "file": "col.tif", "mipmap": true}])",
                          48, 40));
    bool tiled;
    std::string wrap;
    // Each side halved and rounded down to 1 (maketx's and OpenEXR's rule).
    const std::vector<std::pair<int, int>> chain = {{48, 40}, {24, 20}, {12, 10}, {6, 5}, {3, 2}, {1, 1}};
    CHECK(mipLevels(dir / "ao.tx", tiled, wrap) == chain);
    CHECK(tiled);
    CHECK(wrap == "periodic,periodic");  // h has a period: the graph tiles
    CHECK(mipLevels(dir / "col.exr", tiled, wrap) == chain);
    CHECK(tiled);
    CHECK(wrap == "mirror,mirror");
    CHECK(mipLevels(dir / "col.tif", tiled, wrap) == chain);
    CHECK(wrap == "periodic,periodic");
    const std::string first = testing::slurp(dir / "ao.tx");
    // The same graph again (its hash is in the file's provenance, so the same graph text).
    render(dir, graphWith(R"([{"node": "ao", "file": "ao.tx", "dtype": "uint16", "encoding": "linear"},
                              {"node": "col", "file": "col.exr", "mipmap": true, "wrap": "mirror"},
                              {"node": "col", "file": "col.tif", "mipmap": true}])",
                          48, 40));
    CHECK(testing::slurp(dir / "ao.tx") == first);

    // No period anywhere: clamp.
    auto dir2 = testing::scratchDir("tx_clamp");
    render(dir2, R"({"version": 1, "resolution": [16, 16], "nodes": {"c": {"type": "checkerboard"}},
                     "outputs": [{"node": "c", "file": "c.tx"}]})");
    mipLevels(dir2 / "c.tx", tiled, wrap);
    CHECK(wrap == "clamp,clamp");
    // A period given as zeros is no period; a checkerboard's own period tiles
    // (each node that reads a period says whether it repeats).
    render(dir2, R"({"version": 1, "resolution": [16, 16], "nodes": {"c": {"type": "checkerboard", "period": [0, 0]},
                     "p": {"type": "checkerboard", "period": [4, 4]}},
                     "outputs": [{"node": "c", "file": "c.tx"}]})");
    mipLevels(dir2 / "c.tx", tiled, wrap);
    CHECK(wrap == "clamp,clamp");
    render(dir2, R"({"version": 1, "resolution": [16, 16], "nodes": {"c": {"type": "checkerboard", "period": [4, 4]}},
                     "outputs": [{"node": "c", "file": "p.tx"}]})");
    mipLevels(dir2 / "p.tx", tiled, wrap);
    CHECK(wrap == "periodic,periodic");
}

TEST_CASE(".tx: OpenImageIO's TextureSystem reads it as it reads maketx's copy of the plain bake (within 1e-3)") {
    auto dir = testing::scratchDir("tx_ts");
    render(dir, graphWith(R"([{"node": "col", "file": "col.tx", "dtype": "uint16", "encoding": "linear"},
                              {"node": "col", "file": "col.tif", "dtype": "uint16", "encoding": "linear"}])",
                          64, 48));
    const std::string maketx = "maketx --wrap periodic " + (dir / "col.tif").string() + " -o " +
                               (dir / "made.tx").string() + " >/dev/null 2>&1";
    REQUIRE_MESSAGE(std::system(maketx.c_str()) == 0, "maketx (openimageio-tools) must be installed");
    // The process-wide texture system, never destroyed: Debian 12's
    // OpenImageIO 2.4 frees a private one with a mismatched delete, which
    // AddressSanitizer (the sanitizer suite) aborts on.
    OIIO::TextureSystem* ts = OIIO::TextureSystem::create(true);
    OIIO::TextureOpt opt;  // wrap: the file's own (periodic on both)
    double worst = 0;
    int lookups = 0;
    for (int j = 0; j < 9; ++j)
        for (int i = 0; i < 9; ++i)
            for (float width : {0.0f, 0.004f, 0.03f, 0.2f}) {
                // Points across the texture and past its edges (the wrap
                // decides there), isotropic and anisotropic footprints.
                const float s = -0.1f + 1.2f * i / 8, t = -0.1f + 1.2f * j / 8;
                float a[3], b[3];
                REQUIRE(ts->texture(OIIO::ustring((dir / "col.tx").string()), opt, s, t, width, 0, 0, width * 0.3f, 3, a));
                REQUIRE(ts->texture(OIIO::ustring((dir / "made.tx").string()), opt, s, t, width, 0, 0, width * 0.3f, 3, b));
                for (int c = 0; c < 3; ++c) {
                    REQUIRE(std::isfinite(a[c]));
                    worst = std::max(worst, std::abs(double(a[c]) - b[c]));
                }
                ++lookups;
            }
    ts->invalidate_all(true);  // let go of the files
    INFO("largest difference over " << lookups << " lookups: " << worst);
    CHECK(worst <= 1e-3);
}

TEST_CASE("packed and layered outputs stitch back from tiles bit for bit, their channel names and types kept") {
    auto dir = testing::scratchDir("outputs_stitch");
    testing::writeFile(dir / "g.json",
                       graphWith(R"([{"channels": ["ao", "rough", "col.b", "n.g"], "file": "orm.png"},
                                     {"layers": {"height": "h", "normal": {"node": "n", "dtype": "float"}}, "file": "l.exr"}])"));
    const std::string g = (dir / "g.json").string();
    for (const char* part : {"0/3", "1/3", "2/3"}) {
        auto r = testing::runInProcess("render " + g + " -q --tile " + part + " --outdir " + (dir / ("t" + std::string(1, part[0]))).string());
        REQUIRE_MESSAGE(r.status == 0, r.err);
    }
    REQUIRE(testing::runInProcess("render " + g + " -q --outdir " + (dir / "whole").string()).status == 0);
    for (const char* f : {"orm.png", "l.exr"}) {
        INFO(f);
        std::string args = "stitch -o " + (dir / (std::string("s_") + f)).string();
        for (const char* t : {"t0", "t1", "t2"}) args += " " + (dir / t / f).string();
        auto r = testing::runInProcess(args);
        REQUIRE_MESSAGE(r.status == 0, r.err);
        const Read whole = readBack(dir / "whole" / f), stitched = readBack(dir / (std::string("s_") + f));
        CHECK(stitched.names == whole.names);
        CHECK(stitched.values == whole.values);
        for (int c = 0; c < whole.spec.nchannels; ++c) CHECK(stitched.spec.channelformat(c) == whole.spec.channelformat(c));
    }
}

TEST_CASE("the 8-bit sRGB encode by thresholds gives the codes of the formula, at every threshold and across [0, 2]") {
    // Expected: srgbEncode8Exact, round(clamp(srgbEncode(v), 0, 1) * 255)
    // with the IEC 61966-2-1 curve. Every float of [0, 2] was compared once
    // (2^30 + 1 values, no difference); here every 1009th bit pattern, the
    // two floats each side of every code boundary, and the special values.
    size_t compared = 0;
    for (uint32_t b = 0; b <= 0x40000000u; b += 1009) {
        float v;
        std::memcpy(&v, &b, 4);
        if (texbake::srgbEncode8(v) != texbake::srgbEncode8Exact(v)) FAIL_CHECK("differs at " << v);
        ++compared;
    }
    int boundaries = 0, sharedBuckets = 0;
    uint32_t lastBucket = ~0u;
    for (uint32_t b = 1; b < 0x3f800000u;) {  // walk the boundaries: the first float of each code
        float v;
        std::memcpy(&v, &b, 4);
        const int code = texbake::srgbEncode8Exact(v);
        if (code == 255) break;
        uint32_t lo = b, hi = 0x3f800001u;  // the next float whose code is higher
        while (lo < hi) {
            const uint32_t mid = lo + (hi - lo) / 2;
            float m;
            std::memcpy(&m, &mid, 4);
            if (texbake::srgbEncode8Exact(m) > code) hi = mid;
            else lo = mid + 1;
        }
        for (uint32_t d = lo - 2; d <= lo + 2; ++d) {
            float m;
            std::memcpy(&m, &d, 4);
            CHECK(texbake::srgbEncode8(m) == texbake::srgbEncode8Exact(m));
        }
        ++boundaries;
        // The encoder's buckets (2^14 floats from 2^-13 on, bake.cpp) hold at
        // most one boundary each, so its one unconditional step suffices.
        if (lo >= 0x39000000u) {
            const uint32_t bucket = (lo - 0x39000000u) >> 14;
            sharedBuckets += bucket == lastBucket;
            lastBucket = bucket;
        }
        b = lo;
    }
    CHECK(boundaries == 255);  // codes 1..255 each begin somewhere in (0, 1]
    CHECK(sharedBuckets == 0);
    for (float v : {0.0f, -0.0f, -1.0f, 1.0f, 2.0f, 1e30f, INFINITY, -INFINITY, NAN})
        CHECK(texbake::srgbEncode8(v) == texbake::srgbEncode8Exact(v));
    CHECK(texbake::srgbEncode8Exact(1.0f) == 255);
    CHECK(texbake::srgbEncode8Exact(0.0f) == 0);
    MESSAGE(compared << " strided values and " << boundaries << " code boundaries compared");
}

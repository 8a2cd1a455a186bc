// Image textures and MIP maps: exactness, texel centres, wraps, every size,
// degenerate footprints, encodings, and the filters' accuracy ordering.

#include <doctest/doctest.h>

#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <random>

#include "helpers.h"
#include "image/ewa.h"
#include "image/mipmap.h"

using namespace texbake;
namespace fs = std::filesystem;

namespace {

std::vector<float> randomTexels(int w, int h, int c, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> d(0, 1);
    std::vector<float> v(size_t(w) * h * c);
    for (float& x : v) x = d(rng);
    return v;
}

void writeImage(const fs::path& p, int w, int h, int c, const std::vector<float>& data, OIIO::TypeDesc type) {
    auto out = OIIO::ImageOutput::create(p.string());
    REQUIRE(out);
    OIIO::ImageSpec spec(w, h, c, type);
    // The values are stored as given: an alpha channel is not divided out
    // (OIIO's default for PNG), so the file holds exactly `data`.
    spec.attribute("oiio:UnassociatedAlpha", 1);
    REQUIRE(out->open(p.string(), spec));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, data.data()));
    out->close();
}

const Wrap kWraps[] = {Wrap::Repeat, Wrap::Black, Wrap::Clamp};
const char* wrapName(Wrap w) { return w == Wrap::Repeat ? "repeat" : w == Wrap::Black ? "black" : "clamp"; }

}  // namespace

TEST_CASE("a constant image returns its constant exactly under every filter and wrap mode") {
    const float value[3] = {0.3f, 0.6f, 0.9f};
    for (auto size : {std::pair{37, 21}, {1, 1}, {1, 9}, {64, 64}, {3, 1000}}) {
        const int w = size.first, h = size.second;
        std::vector<float> texels(size_t(w) * h * 3);
        for (size_t i = 0; i < texels.size(); ++i) texels[i] = value[i % 3];
        MipMap mip(w, h, 3, texels);
        std::mt19937 rng(5);
        std::uniform_real_distribution<float> st(-3, 4), d(-0.5f, 0.5f), sc(-8, 0);
        for (Wrap wrap : kWraps)
            for (int k = 0; k < 300; ++k) {
                // With black, a bilinear tap of a 1- or 3-texel-wide image always
                // reaches outside: there the constant is rightly blended with 0.
                if (wrap == Wrap::Black && (w < 8 || h < 8)) break;
                float s = st(rng), t = st(rng), scale = std::pow(2.0f, sc(rng));
                float ds[4] = {d(rng) * scale, d(rng) * scale, d(rng) * scale, d(rng) * scale};
                if (wrap == Wrap::Black) {
                    // Black is the constant only where the footprint stays inside.
                    s = 0.4f + 0.2f * (s / 7);
                    t = 0.4f + 0.2f * (t / 7);
                    for (float& x : ds) x *= 1e-3f;
                }
                float out[4][3];
                mip.point(s, t, wrap, out[0]);
                mip.bilinear(0, s, t, wrap, out[1]);
                mip.trilinear(s, t, std::max(std::abs(ds[0]), std::abs(ds[3])), wrap, out[2]);
                mip.ewa(s, t, ds[0], ds[1], ds[2], ds[3], 8, wrap, out[3]);
                for (int f = 0; f < 4; ++f)
                    for (int c = 0; c < 3; ++c) {
                        INFO(w << "x" << h << " " << wrapName(wrap) << " filter " << f << " at (" << s << ", " << t << ")");
                        CHECK(out[f][c] == value[c]);
                    }
            }
        for (int l = 0; l < mip.levels(); ++l)
            for (float v : mip.level(l).texels) CHECK((v == value[0] || v == value[1] || v == value[2]));
    }
}

TEST_CASE("lookups at texel centres return the texels") {
    const int w = 13, h = 7;
    auto texels = randomTexels(w, h, 3, 1);
    MipMap mip(w, h, 3, texels);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            // Texel (x, y) counts rows from the top; t counts from the bottom.
            float s = (x + 0.5f) / w, t = 1 - (y + 0.5f) / h;
            float p[3], b[3];
            mip.point(s, t, Wrap::Repeat, p);
            mip.bilinear(0, s, t, Wrap::Clamp, b);
            for (int c = 0; c < 3; ++c) {
                const float expected = texels[(size_t(y) * w + x) * 3 + c];
                CHECK(p[c] == expected);
                CHECK(b[c] == doctest::Approx(expected).epsilon(1e-6));
            }
        }
}

TEST_CASE("each wrap mode at and beyond the borders") {
    const int w = 5, h = 4;
    auto texels = randomTexels(w, h, 1, 2);
    MipMap mip(w, h, 1, texels);
    auto at = [&](int x, int y) { return texels[size_t(y) * w + x]; };
    float v;
    for (int y = 0; y < h; ++y) {
        // One texel left of the image and far beyond it.
        mip.texel(0, -1, y, Wrap::Repeat, &v);
        CHECK(v == at(w - 1, y));
        mip.texel(0, -1 - 3 * w, y, Wrap::Repeat, &v);
        CHECK(v == at(w - 1, y));
        mip.texel(0, w + 2, y, Wrap::Repeat, &v);
        CHECK(v == at(2, y));
        mip.texel(0, -1, y, Wrap::Clamp, &v);
        CHECK(v == at(0, y));
        mip.texel(0, w + 100, y, Wrap::Clamp, &v);
        CHECK(v == at(w - 1, y));
        mip.texel(0, -1, y, Wrap::Black, &v);
        CHECK(v == 0);
        mip.texel(0, w, y, Wrap::Black, &v);
        CHECK(v == 0);
        mip.texel(0, w - 1, y, Wrap::Black, &v);
        CHECK(v == at(w - 1, y));
    }
    // Through the filters: s just outside [0, 1] at a texel-centre row.
    float t = 1 - 0.5f / h;
    mip.point(-0.1f / w, t, Wrap::Repeat, &v);
    CHECK(v == at(w - 1, 0));
    mip.point(1 + 0.1f / w, t, Wrap::Clamp, &v);
    CHECK(v == at(w - 1, 0));
    mip.point(1 + 0.1f / w, t, Wrap::Black, &v);
    CHECK(v == 0);
    // Bilinear across the repeat seam blends the last and first columns.
    mip.bilinear(0, 0.0f, t, Wrap::Repeat, &v);
    CHECK(v == doctest::Approx(0.5f * (at(w - 1, 0) + at(0, 0))));
    mip.bilinear(0, 0.0f, t, Wrap::Black, &v);
    CHECK(v == doctest::Approx(0.5f * at(0, 0)));
}

TEST_CASE("the pyramid of a non-power-of-two and of a 1x1 image") {
    const int w = 5, h = 3;
    auto texels = randomTexels(w, h, 1, 3);
    MipMap mip(w, h, 1, texels);
    REQUIRE(mip.levels() == 3);
    CHECK(mip.level(1).width == 2);
    CHECK(mip.level(1).height == 1);
    CHECK(mip.level(2).width == 1);
    CHECK(mip.level(2).height == 1);
    double mean0 = 0;
    for (float v : texels) mean0 += v;
    mean0 /= texels.size();
    float lo = *std::min_element(texels.begin(), texels.end()), hi = *std::max_element(texels.begin(), texels.end());
    for (int l = 0; l < mip.levels(); ++l) {
        double mean = 0;
        for (float v : mip.level(l).texels) {
            mean += v;
            CHECK(v >= lo);  // a box filter never rings outside the input's range
            CHECK(v <= hi);
        }
        mean /= mip.level(l).texels.size();
        // Exact-area box filtering keeps the image's mean at every level.
        CHECK(mean == doctest::Approx(mean0).epsilon(1e-6));
    }
    // Level 1's first texel covers source columns [0, 2.5) of row 0..2 (3 rows → 1):
    // the area average, by hand.
    double expect = 0;
    for (int y = 0; y < 3; ++y)
        expect += (texels[y * w + 0] + texels[y * w + 1] + 0.5 * texels[y * w + 2]) / 2.5 / 3;
    CHECK(mip.level(1).texels[0] == doctest::Approx(expect).epsilon(1e-6));

    MipMap one(1, 1, 3, {0.25f, 0.5f, 0.75f});
    CHECK(one.levels() == 1);
    float out[3];
    for (Wrap wrap : {Wrap::Repeat, Wrap::Clamp}) {
        one.ewa(0.3f, 0.7f, 10, 0, 0, 10, 8, wrap, out);
        CHECK(out[1] == 0.5f);
        one.trilinear(-7.3f, 2.2f, 0.5f, wrap, out);
        CHECK(out[2] == 0.75f);
    }
    MipMap tall(1, 9, 1, randomTexels(1, 9, 1, 4));
    CHECK(tall.levels() == 4);  // 1x9, 1x4, 1x2, 1x1
    CHECK(tall.level(3).height == 1);
}

TEST_CASE("EWA is finite and bounded on degenerate ellipses: zero, parallel, huge and non-finite") {
    MipMap mip(64, 48, 3, randomTexels(64, 48, 3, 6));
    const float cases[][4] = {
        {0, 0, 0, 0},                   // a point
        {0.01f, 0.02f, 0.02f, 0.04f},   // parallel differentials
        {0.01f, 0, -0.01f, 0},          // anti-parallel
        {1e-30f, 0, 0, 1e-30f},         // tiny
        {1e30f, 0, 0, 1e30f},           // huge
        {0.5f, 0.001f, 0, 0},           // one axis only, very eccentric
        {NAN, 0, 0, 0.1f},
        {HUGE_VALF, 0, 0, 0.1f},
        {-HUGE_VALF, NAN, 1, 1},
        {3e-3f, 1e6f, 0, 0},
    };
    for (auto& d : cases)
        for (Wrap wrap : kWraps)
            for (float aniso : {1.0f, 8.0f, 64.0f}) {
                float out[3];
                mip.ewa(0.3f, 0.6f, d[0], d[1], d[2], d[3], aniso, wrap, out);
                INFO("(" << d[0] << ", " << d[1] << ", " << d[2] << ", " << d[3] << ") " << wrapName(wrap) << " aniso " << aniso);
                for (float v : out) {
                    CHECK(std::isfinite(v));
                    CHECK(v >= -1e-6f);
                    CHECK(v <= 1 + 1e-6f);
                }
            }
    // The texels one level weighs are bounded by the clamped ellipse's area:
    // major ≤ 64·minor with minor ≈ 1–2 texels at the chosen level.
    const float a0[2] = {128, 0}, a1[2] = {0, 2};
    float out[3];
    int visited = mip.ewaLevel(0, 0.5f, 0.5f, a0, a1, Wrap::Repeat, out);
    CHECK(visited > 0);
    CHECK(visited <= 4 * 129 * 3);
}

TEST_CASE("EWA's axes are scaled so that its weights spread as far as the pixel's box filter") {
    // Expected value: the box filter of a pixel has the second moment 1/12
    // per axis. The EWA weights w = exp(−2r²) − exp(−2) on the unit disk,
    // integrated here by a midpoint sum on a 2000 × 2000 grid (not the
    // closed form the constant was derived from), with the axes scaled by
    // kEwaFootprintScale, must have the same.
    const int n = 2000;
    double w = 0, wx2 = 0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const double x = -1 + (i + 0.5) * 2 / n, y = -1 + (j + 0.5) * 2 / n, r2 = x * x + y * y;
            if (r2 >= 1) continue;
            const double wt = std::exp(-2 * r2) - std::exp(-2.0);
            w += wt;
            wx2 += wt * x * x;
        }
    const double moment = wx2 / w * kEwaFootprintScale * kEwaFootprintScale;
    CHECK(moment == doctest::Approx(1.0 / 12).epsilon(1e-4));
}

TEST_CASE("sRGB decoding round-trips every 8-bit value through a real PNG, the image node and an sRGB output") {
    fs::path dir = testing::scratchDir("srgb");
    std::vector<float> ramp(256);
    for (int i = 0; i < 256; ++i) ramp[i] = i / 255.0f;
    writeImage(dir / "ramp.png", 256, 1, 1, ramp, OIIO::TypeDesc::UINT8);
    testing::writeFile(dir / "g.json", R"({"version": 1, "resolution": [256, 1],
        "nodes": {"i": {"type": "image", "filename": "ramp.png", "filter": "point"}},
        "outputs": [{"node": "i", "file": "out.png"}, {"node": "i", "file": "linear.exr", "dtype": "float"}]})");
    auto r = testing::runTexbake("render " + (dir / "g.json").string());
    REQUIRE(r.status == 0);
    auto in = OIIO::ImageInput::open((dir / "out.png").string());
    REQUIRE(in);
    std::vector<uint8_t> got(256);
    in->read_image(0, 0, 0, 1, OIIO::TypeDesc::UINT8, got.data());
    for (int i = 0; i < 256; ++i) CHECK(int(got[i]) == i);
    // The linear values are the sRGB decode of the 8-bit codes (IEC 61966-2-1).
    auto lin = OIIO::ImageInput::open((dir / "linear.exr").string());
    std::vector<float> v(256);
    lin->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, v.data());
    for (int i = 0; i < 256; ++i) {
        double c = i / 255.0, expected = c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
        CHECK(v[i] == doctest::Approx(expected).epsilon(1e-5));
    }
}

TEST_CASE("image loading: channels, bit depths and encodings") {
    fs::path dir = testing::scratchDir("channels");
    std::vector<float> grey(4 * 4 * 2, 0.5f), rgba(4 * 4 * 4, 0.25f);
    writeImage(dir / "ga.png", 4, 4, 2, grey, OIIO::TypeDesc::UINT8);
    writeImage(dir / "rgba.exr", 4, 4, 4, rgba, OIIO::TypeDesc::HALF);
    writeImage(dir / "g16.tif", 4, 4, 1, std::vector<float>(16, 0.5f), OIIO::TypeDesc::UINT16);
    writeImage(dir / "rgb.jpg", 4, 4, 3, std::vector<float>(48, 0.5f), OIIO::TypeDesc::UINT8);
    writeImage(dir / "rgb.hdr", 4, 4, 3, std::vector<float>(48, 2.5f), OIIO::TypeDesc::FLOAT);
    testing::writeFile(dir / "g.json", R"({"version": 1, "resolution": [4, 4], "nodes": {
        "ga": {"type": "image", "filename": "ga.png", "filter": "bilinear"},
        "rgba": {"type": "image", "filename": "rgba.exr"},
        "g16": {"type": "image", "filename": "g16.tif", "encoding": "gamma 2", "scale": 2, "invert": true},
        "jpg": {"type": "image", "filename": "rgb.jpg", "filter": "point"},
        "hdr": {"type": "image", "filename": "rgb.hdr", "filter": "trilinear"}},
        "outputs": [{"node": "ga", "file": "ga.exr"}, {"node": "rgba", "file": "rgba.exr"}, {"node": "g16", "file": "g16.exr"},
                    {"node": "jpg", "file": "jpg.exr"}, {"node": "hdr", "file": "hdr.exr"}]})");
    texbake::Graph g = texbake::Graph::load(dir / "g.json");
    auto cg = texbake::compile(g);
    CHECK(cg->outputs[0].channels == 1);  // grey + alpha → float (alpha dropped)
    CHECK(cg->outputs[1].channels == 3);  // RGBA → RGB
    CHECK(cg->outputs[2].channels == 1);
    for (auto& o : cg->outputs) o.dtype = texbake::DType::Float, o.srgb = false;
    auto images = texbake::bake(*cg, {});
    // 8-bit grey 0.5 (code 128) decodes through sRGB; 16-bit is linear unless told.
    CHECK(images[0].valueAsFloat(0) == doctest::Approx(texbake::srgbDecode(128 / 255.0f)).epsilon(1e-6));
    CHECK(images[1].valueAsFloat(0) == 0.25f);
    // gamma 2: 0.5² = 0.25; scale 2 → 0.5; invert → 0.5 (pbrt-v4's order).
    CHECK(images[2].valueAsFloat(0) == doctest::Approx(1 - 2 * std::pow(32768 / 65535.0, 2.0)).epsilon(1e-4));
    // JPEG is 8-bit (sRGB; lossy, so only near code 128); Radiance HDR is float,
    // linear, and above 1.
    CHECK(images[3].valueAsFloat(0) == doctest::Approx(texbake::srgbDecode(128 / 255.0f)).epsilon(0.03));
    CHECK(images[4].valueAsFloat(0) == doctest::Approx(2.5f).epsilon(0.01));
}

TEST_CASE("an image file written again is read again by the next bake in the same process") {
    // The image cache lives as long as the process (a batch of variants reads
    // each image once), so a library user or a test that rewrites an input
    // must not get the old pixels. Expected values: the constants written.
    fs::path dir = testing::scratchDir("reread");
    testing::writeFile(dir / "g.json", R"({"version": 1, "resolution": [2, 2], "nodes": {
        "img": {"type": "image", "filename": "c.exr", "filter": "point"}},
        "outputs": [{"node": "img", "file": "o.exr", "dtype": "float"}]})");
    for (float v : {0.25f, 0.75f, 0.5f}) {
        writeImage(dir / "c.exr", 2, 2, 1, std::vector<float>(4, v), OIIO::TypeDesc::FLOAT);  // same size each time
        texbake::Graph g = texbake::Graph::load(dir / "g.json");
        auto images = texbake::bake(*texbake::compile(g), {});
        CHECK(images[0].valueAsFloat(0) == v);
        CHECK(images[0].valueAsFloat(3) == v);
    }
}

TEST_CASE("on the receding plane with a checker image, RMSE falls in the order point > bilinear > trilinear > ewa") {
    auto scene = [](const char* filter) {
        return std::string(R"({"version": 1, "resolution": [160, 120],
          "camera": {"type": "perspective", "eye": [0, 0, 1], "look_at": [0, 8, 0.3], "up": [0, 0, 1], "fov": 50},
          "nodes": {"i": {"type": "image", "filename": ")") + testing::sourcePath("data/images/checker.png") +
               R"(", "filter": ")" + filter + R"(", "mapping": {"type": "mapping", "kind": "uv", "uscale": 0.25, "vscale": 0.25}}},
          "outputs": [{"node": "i", "file": "i.exr", "dtype": "float"}]})";
    };
    auto ref = testing::bakeFloat(scene("point"), true, 256);
    double e[4];
    const char* names[4] = {"point", "bilinear", "trilinear", "ewa"};
    for (int k = 0; k < 4; ++k) e[k] = testing::rmse(testing::bakeFloat(scene(names[k])), ref);
    MESSAGE("checker image on the receding plane 160x120, RMSE vs --reference --spp 256: point " << e[0] << ", bilinear "
                                                                                                 << e[1] << ", trilinear " << e[2] << ", ewa " << e[3]);
    CHECK(e[0] > e[1]);
    CHECK(e[1] > e[2]);
    CHECK(e[2] > e[3]);
}

// The image node runs EWA through ewaBatch, whose texel sums take the
// AVX-512 kernel where the CPU has it (8 lookups' ellipses in the lanes of
// one register); ewa() is the scalar definition. They must agree on every
// bit, for every wrap mode, for grey and RGB, small and large ellipses,
// centres far outside the image, and the degenerate footprints that take
// the direct paths.
TEST_CASE("batched EWA gives the bits of per-lookup EWA, on every wrap mode and channel count") {
    std::mt19937 rng(21);
    std::uniform_real_distribution<float> pos(-1.5f, 2.5f), der(-0.05f, 0.05f), tiny(-1e-4f, 1e-4f);
    for (int channels : {1, 3}) {
        MipMap mip(37, 24, channels, randomTexels(37, 24, channels, 5));
        const size_t n = 613;  // several groups of 8 and a tail
        std::vector<float> s(n), t(n), a(n), b(n), c(n), d(n);
        for (size_t i = 0; i < n; ++i) {
            s[i] = pos(rng);
            t[i] = pos(rng);
            bool small = i % 3 == 0;
            a[i] = small ? tiny(rng) : der(rng);
            b[i] = small ? tiny(rng) : der(rng);
            c[i] = small ? tiny(rng) : der(rng) * 8;  // long, thin footprints
            d[i] = small ? tiny(rng) : der(rng) * 8;
        }
        s[7] = 1e7f;                 // far away: reduced modulo the image first
        a[11] = NAN;                 // no footprint: the point
        c[12] = INFINITY;            // infinite: the top level
        a[13] = b[13] = c[13] = d[13] = 0;  // a point
        a[14] = 0.9f, d[14] = 0.9f;  // beyond the pyramid
        for (Wrap wrap : kWraps)
            for (float aniso : {1.0f, 8.0f, 64.0f}) {
                std::vector<float> batch(n * channels), single(n * channels);
                EwaScratch scratch;
                mip.ewaBatch(s.data(), t.data(), a.data(), b.data(), c.data(), d.data(), n, aniso, wrap,
                             batch.data(), scratch);
                for (size_t i = 0; i < n; ++i) mip.ewa(s[i], t[i], a[i], b[i], c[i], d[i], aniso, wrap, &single[i * channels]);
                INFO(wrapName(wrap) << ", " << channels << " channels, maxanisotropy " << aniso);
                CHECK(std::memcmp(batch.data(), single.data(), batch.size() * sizeof(float)) == 0);
            }
    }
}

TEST_CASE("a lat-long image through layout latlong equals its transposed, flipped copy through pbrt's layout") {
    // The two layouts differ by a transpose and a vertical flip of the image
    // (latlong s = pbrt t, latlong t = 1 − pbrt s), so the bakes must agree
    // texel for texel; only float rounding of 1 − s may move a lookup.
    namespace fs = std::filesystem;
    fs::path dir = testing::scratchDir("latlong");
    const std::string globe = testing::sourcePath("data/images/globe.png");
    OIIO::ImageBuf src(globe), tr, pbrt;
    REQUIRE(OIIO::ImageBufAlgo::transpose(tr, src));
    REQUIRE(OIIO::ImageBufAlgo::flip(pbrt, tr));
    REQUIRE(pbrt.write((dir / "globe_pbrt.png").string()));
    REQUIRE(pbrt.spec().width == src.spec().height);
    auto graph = [](const std::string& file, const std::string& layout, const std::string& filter) {
        return R"({"version": 1, "resolution": [96, 96], "surface": {"shape": "sphere"},
          "camera": {"type": "perspective", "eye": [2.2, 0.4, 2.2], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov": 45},
          "nodes": {"g": {"type": "image", "filename": ")" + file + R"(", "filter": ")" + filter + R"(",
                          "mapping": {"type": "mapping", "kind": "spherical", "layout": ")" + layout + R"("}}},
          "outputs": [{"node": "g", "file": "x.exr"}]})";
    };
    for (const char* filter : {"point", "bilinear", "ewa"}) {
        INFO("filter " << filter);
        auto a = testing::bakeFloat(graph(globe, "latlong", filter));
        auto b = testing::bakeFloat(graph((dir / "globe_pbrt.png").string(), "pbrt", filter));
        REQUIRE(a.size() == b.size());
        double maxDiff = 0;
        size_t far = 0;
        for (size_t i = 0; i < a.size(); ++i) {
            maxDiff = std::max(maxDiff, double(std::abs(a[i] - b[i])));
            far += std::abs(a[i] - b[i]) > 1e-3f;
        }
        // Point sampling may pick the neighbouring texel where 1 − s rounds
        // across a texel edge; a handful of values at most.
        CHECK(far <= a.size() / 1000);
        // Measured: 0 (point), 2e-7 (bilinear), 5e-5 (EWA, whose footprint
        // axes swap roles and sum in another order).
        if (std::string(filter) != "point") CHECK(maxDiff < 2e-4);
    }
}

TEST_CASE("an image's channel choice: one channel, alpha, pbrt-v4's mean and pbrt-v3's luminance of RGB files") {
    // Expected values written out from the definitions, not from texbake:
    // sRGB decoding by IEC 61966-2-1, pbrt-v4's float from RGB the mean of
    // the decoded channels (MIPMap::Bilerp<Float>), pbrt-v3's the Y weights
    // of RGBSpectrum::y() over the file's values, then decoded.
    fs::path dir = testing::scratchDir("channel_choice");
    const int W = 8, H = 4;
    std::vector<float> rgba(size_t(W) * H * 4);
    for (int i = 0; i < W * H; ++i) {
        rgba[i * 4 + 0] = float((i * 37) % 256) / 255.0f;
        rgba[i * 4 + 1] = float((i * 91 + 17) % 256) / 255.0f;
        rgba[i * 4 + 2] = float((i * 53 + 101) % 256) / 255.0f;
        rgba[i * 4 + 3] = float((i * 29 + 3) % 256) / 255.0f;
    }
    std::vector<float> rgb(size_t(W) * H * 3), ga(size_t(W) * H * 2);
    for (int i = 0; i < W * H; ++i) {
        for (int c = 0; c < 3; ++c) rgb[i * 3 + c] = rgba[i * 4 + c];
        ga[i * 2] = rgba[i * 4], ga[i * 2 + 1] = rgba[i * 4 + 3];
    }
    writeImage(dir / "rgba.png", W, H, 4, rgba, OIIO::TypeDesc::UINT8);
    writeImage(dir / "rgb.png", W, H, 3, rgb, OIIO::TypeDesc::UINT8);
    writeImage(dir / "rgb.exr", W, H, 3, rgb, OIIO::TypeDesc::FLOAT);
    writeImage(dir / "ga.png", W, H, 2, ga, OIIO::TypeDesc::UINT8);
    std::vector<float> opaque = rgba;
    for (int i = 0; i < W * H; ++i) opaque[i * 4 + 3] = 1;
    writeImage(dir / "opaque.png", W, H, 4, opaque, OIIO::TypeDesc::UINT8);
    auto srgb = [](double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); };
    struct Case {
        const char *file, *channel;
        std::function<double(int)> expected;  // texel i's value
    };
    const Case cases[] = {
        {"rgba.png", "r", [&](int i) { return srgb(rgba[i * 4 + 0]); }},
        {"rgba.png", "g", [&](int i) { return srgb(rgba[i * 4 + 1]); }},
        {"rgba.png", "b", [&](int i) { return srgb(rgba[i * 4 + 2]); }},
        {"rgba.png", "a", [&](int i) { return double(rgba[i * 4 + 3]); }},  // alpha as stored
        {"rgb.png", "mean", [&](int i) { return (srgb(rgb[i * 3]) + srgb(rgb[i * 3 + 1]) + srgb(rgb[i * 3 + 2])) / 3; }},
        {"rgb.png", "luminance",
         [&](int i) { return srgb(0.212671 * rgb[i * 3] + 0.715160 * rgb[i * 3 + 1] + 0.072169 * rgb[i * 3 + 2]); }},
        {"rgb.exr", "luminance", [&](int i) { return 0.212671 * rgb[i * 3] + 0.715160 * rgb[i * 3 + 1] + 0.072169 * rgb[i * 3 + 2]; }},
        {"rgb.exr", "mean", [&](int i) { return (rgb[i * 3] + rgb[i * 3 + 1] + rgb[i * 3 + 2]) / 3.0; }},
        {"ga.png", "g", [&](int i) { return srgb(ga[i * 2]); }},  // a grey file's grey
        {"ga.png", "a", [&](int i) { return double(ga[i * 2 + 1]); }},
        // pbrt-v4's bilinear: an RGBA file's alpha, unless it is 1 everywhere.
        {"rgba.png", "mean-or-alpha", [&](int i) { return double(rgba[i * 4 + 3]); }},
        {"opaque.png", "mean-or-alpha",
         [&](int i) { return (srgb(rgba[i * 4]) + srgb(rgba[i * 4 + 1]) + srgb(rgba[i * 4 + 2])) / 3; }},
        {"rgb.png", "mean-or-alpha", [&](int i) { return (srgb(rgb[i * 3]) + srgb(rgb[i * 3 + 1]) + srgb(rgb[i * 3 + 2])) / 3; }},
    };
    for (const Case& k : cases) {
        const std::string what = std::string(k.file) + " " + k.channel;
        CAPTURE(what);
        testing::writeFile(dir / "g.json", std::string(R"({"version": 1, "resolution": [8, 4], "nodes": {
            "i": {"type": "image", "filename": ")") + k.file + R"(", "filter": "point", "channel": ")" + k.channel + R"("}},
            "outputs": [{"node": "i", "file": "o.exr", "dtype": "float"}]})");
        auto cg = texbake::compile(texbake::Graph::load(dir / "g.json"));
        REQUIRE(cg->outputs[0].channels == 1);
        auto images = texbake::bake(*cg, {});
        // The bake grid's pixel (x, y) is the file's texel (x, y): both count
        // rows from the top ((s, t) = (0, 0) is the lower left of each).
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x)
                CHECK(images[0].valueAsFloat(size_t(y) * W + x) == doctest::Approx(k.expected(y * W + x)).epsilon(1e-5));
    }
    // An alpha an RGB file does not have: a one-line error at the parameter.
    testing::writeFile(dir / "bad.json", R"({"version": 1, "resolution": [8, 4], "nodes": {
        "i": {"type": "image", "filename": "rgb.png", "channel": "a"}}, "outputs": [{"node": "i", "file": "o.png"}]})");
    auto r = testing::runTexbake("render " + (dir / "bad.json").string() + " --outdir " + (dir / "out").string());
    CHECK(r.status == 1);
    CHECK(r.err.find("/nodes/i/channel: image ") != std::string::npos);
    CHECK(r.err.find("has no alpha channel (3 channels)") != std::string::npos);
    CHECK(!fs::exists(dir / "out" / "o.png"));
}

TEST_CASE("the level rules pbrt-v4 and pbrt-v3: pbrt's MIP level for point, bilinear and trilinear, written out") {
    // A 16x16 random grey image baked on the 16x16 grid through a uv mapping
    // scaled by k, so ∂s/∂x = k/16 and |∂t/∂y| = k/16: pbrt's width = 2k/16
    // and level = 4 + log2(k/8) = 1 + log2(k). Expected values from the
    // test's own 2x2 box pyramid (a power-of-two image: pbrt's and texbake's
    // pyramids agree) and pbrt's MIPMap::Filter written out below.
    const int N = 16;
    fs::path dir = testing::scratchDir("pbrt_levels");
    const std::vector<float> img = randomTexels(N, N, 1, 4242);
    writeImage(dir / "r.exr", N, N, 1, img, OIIO::TypeDesc::FLOAT);
    std::vector<std::vector<double>> pyr{std::vector<double>(img.begin(), img.end())};
    for (int w = N; w > 1; w /= 2) {
        const auto& a = pyr.back();
        std::vector<double> b(size_t(w / 2) * (w / 2));
        for (int y = 0; y < w / 2; ++y)
            for (int x = 0; x < w / 2; ++x)
                b[y * (w / 2) + x] = (a[2 * y * w + 2 * x] + a[2 * y * w + 2 * x + 1] + a[(2 * y + 1) * w + 2 * x] +
                                      a[(2 * y + 1) * w + 2 * x + 1]) / 4;
        pyr.push_back(b);
    }
    auto at = [&](int l, int x, int y) {  // repeat wrap
        const int w = N >> l;
        x = ((x % w) + w) % w, y = ((y % w) + w) % w;
        return pyr[l][y * w + x];
    };
    // (s, t) = (0, 0) is the image's lower left; rows are stored from the top.
    auto bilerp = [&](int l, double s, double t) {
        const int w = N >> l;
        const double x = s * w - 0.5, y = (1 - t) * w - 0.5;
        const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
        const double fx = x - x0, fy = y - y0;
        return (1 - fx) * (1 - fy) * at(l, x0, y0) + fx * (1 - fy) * at(l, x0 + 1, y0) +
               (1 - fx) * fy * at(l, x0, y0 + 1) + fx * fy * at(l, x0 + 1, y0 + 1);
    };
    auto point = [&](int l, double s, double t) {
        const int w = N >> l;
        return at(l, int(std::floor(s * w)), int(std::floor((1 - t) * w)));
    };
    // pbrt's Filter for point (0), bilinear (1) and trilinear (2): nLevels = 5.
    auto pbrt = [&](int kind, bool v3, double s, double t, double k) {
        const double width = 2 * k / N, level = 5 - 1 + std::log2(width);
        if (level >= 4) return pyr[4][0];
        const int i = std::max(0, int(std::floor(level)));
        if (kind == 0) return point(i, s, t);
        if (kind == 1) return bilerp(i, s, t);
        if (v3 ? level < 0 : i == 0) return bilerp(0, s, t);
        return (1 - (level - i)) * bilerp(i, s, t) + (level - i) * bilerp(i + 1, s, t);
    };
    const char* filters[] = {"point", "bilinear", "trilinear"};
    for (const double k : {0.3, 0.7, 1.0, 1.5, 3.0, 5.0, 40.0})
        for (int kind = 0; kind < 3; ++kind)
            for (const bool v3 : {false, true}) {
                if (v3 && kind < 2) continue;  // pbrt-v3 has trilinear and EWA only
                const std::string what = std::string(filters[kind]) + (v3 ? " pbrt-v3" : " pbrt-v4") + " k " + std::to_string(k);
                CAPTURE(what);
                const std::string g = R"({"version": 1, "resolution": [16, 16], "nodes": {"i": {"type": "image",
                    "filename": ")" + (dir / "r.exr").string() + R"(", "filter": ")" + filters[kind] + R"(",
                    "level": ")" + (v3 ? "pbrt-v3" : "pbrt-v4") + R"(", "mapping": {"type": "mapping", "kind": "uv",
                    "uscale": )" + std::to_string(k) + R"(, "vscale": )" + std::to_string(k) + R"(}}},
                    "outputs": [{"node": "i", "file": "o.exr"}]})";
                const auto v = testing::bakeFloat(g);
                REQUIRE(v.size() == size_t(N) * N);
                double worst = 0;
                for (int y = 0; y < N; ++y)
                    for (int x = 0; x < N; ++x) {
                        const double s = k * (x + 0.5) / N, t = k * (1 - (y + 0.5) / N);
                        worst = std::max(worst, std::abs(v[size_t(y) * N + x] - pbrt(kind, v3, s, t, k)));
                    }
                CHECK(worst < 2e-5);
            }
    // A minified stripe image (16 texels over 6 pixels): pbrt-v4's bilinear
    // (its default) reads level 2, where the stripes average to 0.5; the
    // finest level aliases.
    std::vector<float> stripes(size_t(N) * N);
    for (int i = 0; i < N * N; ++i) stripes[i] = float(i % 2);
    writeImage(dir / "stripes.exr", N, N, 1, stripes, OIIO::TypeDesc::FLOAT);
    for (const char* level : {"texbake", "pbrt-v4"}) {
        const auto v = testing::bakeFloat(R"({"version": 1, "resolution": [6, 6], "nodes": {"i": {"type": "image",
            "filename": ")" + (dir / "stripes.exr").string() + R"(", "filter": "bilinear", "level": ")" + level + R"("}},
            "outputs": [{"node": "i", "file": "o.exr"}]})");
        double lo = 1, hi = 0;
        for (float x : v) lo = std::min(lo, double(x)), hi = std::max(hi, double(x));
        if (std::string(level) == "pbrt-v4") CHECK((lo == doctest::Approx(0.5) && hi == doctest::Approx(0.5)));
        else CHECK(hi - lo > 0.6);  // texel positions 2.67 apart: 0.17 … 0.83
    }
}

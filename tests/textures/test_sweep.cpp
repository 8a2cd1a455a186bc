// The magnitude sweep: every registered texture node × the antialiasing
// choices it has (every `aamode` or `filter`, each other choice and small
// integer one at a time) × every mapping kind it takes, with offsets from 0 to
// ±3.4·10³⁸ and scales from 0 and 10⁻⁴⁵ (a float denormal) to 10³⁸, × four
// surfaces (the bake grid, a camera onto the plane, the sphere, the
// cylinder); and every node without a mapping fed extremes through each of
// its number, range, stops and texture parameters. Everything is read from
// the registry, so a new node, choice or mapping kind is swept without anyone
// adding it here.
//
// Each bake must
//  - finish: a watchdog ends the program, naming the case, when one bake
//    takes 10 s; and take at most max(20 × the same bake at the origin,
//    0.5 s) (20×: antialias takes up to strata² = 16 sub-samples where the
//    footprint grows with the magnitude; a 12 × 8 bake takes about 1 ms, up
//    to 85 ms under the sanitizers, so the floor keeps their and a busy
//    machine's timing out of the verdict; the hang this bound is for never
//    finishes at all);
//  - be finite, every channel of every pixel;
//  - stay inside the node's documented range (NodeType::range, printed by
//    `texbake nodes`) where it has one — in the mapping sweep, whose other
//    parameters are at their defaults (the range is stated for those).
//
// The suite bakes a deterministic sample: every node × choice × mapping kind
// × surface, each at all six offsets with the scales rotating (an eighth of
// the product); TEXBAKE_SWEEP=full bakes the whole product (scripts/fuzz.sh
// does, under ASan + UBSan). Expected values: none are taken from the code;
// the bounds are the properties above, and the two values checked exactly
// (dots far out and bilerp of equal corners) come from their definitions.

#include <doctest/doctest.h>

#include <OpenImageIO/imageio.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <mutex>
#include <thread>

#include "helpers.h"
#include "texbake/error.h"
#include "texbake/registry.h"

using namespace texbake;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

/// Ends the program, naming the case, if a bake runs longer than kHang: a
/// hang must fail the suite with its case, not wait for CTest's timeout.
class Watchdog {
  public:
    static constexpr auto kHang = std::chrono::seconds(10);
    Watchdog() : thread_([this] { watch(); }) {}
    ~Watchdog() {
        {
            std::lock_guard<std::mutex> l(m_);
            stop_ = true;
        }
        cv_.notify_all();
        thread_.join();
    }
    void start(const std::string& what) {
        std::lock_guard<std::mutex> l(m_);
        what_ = what;
        since_ = Clock::now();
        busy_ = true;
    }
    void done() {
        std::lock_guard<std::mutex> l(m_);
        busy_ = false;
    }

  private:
    void watch() {
        std::unique_lock<std::mutex> l(m_);
        while (!stop_) {
            cv_.wait_for(l, std::chrono::milliseconds(200));
            if (busy_ && Clock::now() - since_ > kHang) {
                std::fprintf(stderr, "sweep: a bake did not finish within 10 s (a hang): %s\n", what_.c_str());
                std::fflush(stderr);
                std::_Exit(1);
            }
        }
    }
    std::mutex m_;
    std::condition_variable cv_;
    std::string what_;
    Clock::time_point since_;
    bool busy_ = false, stop_ = false;
    std::thread thread_;
};

constexpr double kOffsets[] = {0, 1e7, 1e16, -3e38, 3.4e38, 1e-45};
constexpr double kScales[] = {1, 1e-30, 1e6, 1e30, 0, 1e-38, 1e38, 1e-45};
constexpr int kNumOffsets = int(std::size(kOffsets)), kNumScales = int(std::size(kScales));

/// The surfaces: the bake grid and three camera views, each with its top-level keys.
const char* const kSurfaces[] = {
    "",
    R"("camera": {"type": "perspective", "eye": [0.3, -2, 1], "look_at": [0.5, 0.5, 0], "up": [0, 0, 1], "fov": 70},)",
    R"("surface": {"shape": "sphere"}, "camera": {"type": "perspective", "eye": [0, -3, 0.5], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov": 45},)",
    R"("surface": {"shape": "cylinder"}, "camera": {"type": "perspective", "eye": [2.5, -2.5, 1.5], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov": 50},)",
};
const char* const kSurfaceNames[] = {"grid", "plane camera", "sphere", "cylinder"};

bool fullSweep() {
    const char* e = std::getenv("TEXBAKE_SWEEP");
    return e && std::string(e) == "full";
}

/// A small float image for nodes that need a file (the image node's `filename`).
std::string sweepImage() {
    static const std::string path = [] {
        fs::path p = testing::scratchDir("sweep") / "ramp.exr";
        std::vector<float> px(8 * 8);
        for (size_t i = 0; i < px.size(); ++i) px[i] = float(i) / 63.0f;
        auto out = OIIO::ImageOutput::create(p.string());
        OIIO::ImageSpec spec(8, 8, 1, OIIO::TypeDesc::FLOAT);
        REQUIRE(out->open(p.string(), spec));
        out->write_image(OIIO::TypeDesc::FLOAT, px.data());
        out->close();
        return p.string();
    }();
    return path;
}

/// A value for a required parameter, by its kind; a kind the sweep cannot
/// fill fails (so a new node with a new kind of required input is noticed).
json requiredValue(const NodeType& t, const ParamSpec& p) {
    switch (p.kind) {
    case ParamKind::String: return sweepImage();
    case ParamKind::Value: return 0.5;
    case ParamKind::Texture:
    case ParamKind::FloatTexture: return json{{"type", "fbm"}};  // a varying float
    default: FAIL("the sweep has no value for required parameter " << t.name << "." << p.name); return nullptr;
    }
}

json nodeWithRequired(const NodeType& t) {
    json n = {{"type", t.name}};
    for (const ParamSpec& p : t.params)
        if (p.required || (p.def.is_null() && p.kind == ParamKind::String && p.name == "filename"))
            n[p.name] = requiredValue(t, p);
    return n;
}

/// The node's variants: every choice of its `aamode` or `filter` (its
/// antialiasing), each crossed with the defaults and with every other
/// choice and small integer choice (≤ 4 values) one at a time.
std::vector<json> variants(const NodeType& t) {
    std::vector<json> primary = {json::object()};
    for (const ParamSpec& p : t.params)
        if (p.kind == ParamKind::Enum && (p.name == "aamode" || p.name == "filter")) {
            primary.clear();
            for (const std::string& c : p.choices) primary.push_back({{p.name, c}});
        }
    std::vector<json> secondary = {json::object()};
    for (const ParamSpec& p : t.params) {
        if (p.name == "aamode" || p.name == "filter") continue;
        if (p.kind == ParamKind::Enum) {
            for (const std::string& c : p.choices)
                if (json(c) != p.def) secondary.push_back({{p.name, c}});
        } else if (p.kind == ParamKind::Int && std::isfinite(p.lo) && std::isfinite(p.hi) && p.hi - p.lo <= 3) {
            for (int v = int(p.lo); v <= int(p.hi); ++v)
                if (json(v) != p.def) secondary.push_back({{p.name, v}});
        }
    }
    std::vector<json> out;
    for (const json& a : primary)
        for (const json& b : secondary) {
            json v = a;
            v.update(b);
            out.push_back(v);
        }
    return out;
}

/// The mapping of `kind` at offset o and scale k, from its parameters' kinds:
/// a float parameter whose default is 1 takes k, one whose default is 0 takes
/// o (the second of them −o/2, so the axes differ), a vector is scaled by k,
/// a transform scales by k, then translates by (o, −o/2, o/4).
json mappingAt(const NodeType& m, double o, double k) {
    json j = {{"type", "mapping"}, {"kind", m.name}};
    int zeros = 0;
    for (const ParamSpec& p : m.params) {
        if (p.kind == ParamKind::Float && p.def.is_number()) {
            if (p.def.get<double>() == 1) j[p.name] = k;
            if (p.def.get<double>() == 0) j[p.name] = zeros++ == 0 ? o : -0.5 * o;
        } else if (p.kind == ParamKind::Vec3 && p.def.is_array()) {
            json v = json::array();
            for (const json& x : p.def) v.push_back(x.get<double>() * k);
            j[p.name] = v;
        } else if (p.kind == ParamKind::Transform) {
            j[p.name] = json::array({json{{"scale", k}}, json{{"translate", {o, -0.5 * o, 0.25 * o}}}});
        }
    }
    return j;
}

std::string graphText(const json& node, const std::string& surface, double background, int w = 12, int h = 8) {
    json nodes = {{"t", node}};
    return R"({"version": 1, "resolution": [)" + std::to_string(w) + ", " + std::to_string(h) + "], " + surface +
           R"( "background": )" + json(background).dump() + R"(, "nodes": )" + nodes.dump() +
           R"(, "outputs": [{"node": "t", "file": "o.exr", "dtype": "float"}]})";
}

struct Baked {
    std::vector<float> values;
    double seconds = 0;
};

/// Compiles and bakes on one thread, timed; throws texbake::Error as compile does.
Baked bakeTimed(const std::string& text) {
    Graph g = testing::graphFromText(text);
    const auto t0 = Clock::now();
    auto cg = compile(g);
    for (auto& o : cg->outputs) {
        o.dtype = DType::Float;
        o.srgb = false;
    }
    BakeOptions bo;
    bo.threads = 1;
    auto images = bake(*cg, bo);
    Baked b;
    b.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    b.values.resize(images[0].bytes.size() / 4);
    for (size_t i = 0; i < b.values.size(); ++i) b.values[i] = images[0].valueAsFloat(i);
    return b;
}

struct Tally {
    size_t bakes = 0, skipped = 0;
    double seconds = 0, slowest = 0;
    std::string slowestCase;
};

/// Bakes one case and checks it: finite, within [lo, hi], at most the time bound.
void check(Watchdog& dog, Tally& tally, const std::string& what, const std::string& text, double originSeconds,
           double lo, double hi) {
    dog.start(what);
    Baked b = bakeTimed(text);
    dog.done();
    ++tally.bakes;
    tally.seconds += b.seconds;
    if (b.seconds > tally.slowest) tally.slowest = b.seconds, tally.slowestCase = what;
    const double bound = std::max(20 * originSeconds, 0.5);
    size_t bad = 0, outside = 0;
    float worst = 0;
    for (float x : b.values) {
        if (!std::isfinite(x)) ++bad;
        else if (!(x >= lo - 1e-6 * std::abs(lo) && x <= hi + 1e-6 * std::abs(hi))) ++outside, worst = x;  // up to float rounding
    }
    if (bad || outside || b.seconds > bound) {
        INFO(what);
        CHECK_MESSAGE(bad == 0, bad << " non-finite values");
        CHECK_MESSAGE(outside == 0, outside << " values outside the documented [" << lo << ", " << hi << "], e.g. " << worst);
        CHECK_MESSAGE(b.seconds <= bound, "took " << b.seconds << " s, over the bound " << bound << " s");
    }
}

}  // namespace

TEST_CASE("sweep: every node with a mapping, every choice, every mapping kind, at extreme offsets and scales") {
    const Registry& reg = builtinRegistry();
    const bool full = fullSweep();
    Watchdog dog;
    Tally tally;
    size_t combo = 0;
    for (const NodeType& t : reg.textures()) {
        if (!t.param("mapping")) continue;
        size_t accepted = 0;
        for (const json& v : variants(t))
            for (const NodeType& m : reg.mappings())
                for (int sf = 0; sf < int(std::size(kSurfaces)); ++sf, ++combo) {
                    json node = nodeWithRequired(t);
                    node.update(v);
                    const double bg = std::isfinite(t.range.lo) ? t.range.lo : 0;
                    node["mapping"] = mappingAt(m, 0, 1);
                    const std::string base =
                        t.name + " " + v.dump() + " on " + m.name + " mapping, " + kSurfaceNames[sf];
                    double origin;
                    try {
                        origin = bakeTimed(graphText(node, kSurfaces[sf], bg)).seconds;
                    } catch (const Error&) {
                        ++tally.skipped;  // a mapping kind the node does not take (2D vs 3D)
                        continue;
                    }
                    ++accepted;
                    for (int oi = 0; oi < kNumOffsets; ++oi)
                        for (int si = 0; si < kNumScales; ++si) {
                            if (!full && si != int((size_t(oi) + combo) % kNumScales)) continue;
                            node["mapping"] = mappingAt(m, kOffsets[oi], kScales[si]);
                            char mag[80];
                            std::snprintf(mag, sizeof mag, " at offset %g, scale %g", kOffsets[oi], kScales[si]);
                            check(dog, tally, base + mag, graphText(node, kSurfaces[sf], bg), origin, t.range.lo,
                                  t.range.hi);
                        }
                }
        INFO(t.name);
        CHECK_MESSAGE(accepted > 0, "no mapping kind compiled for " << t.name);
    }
    MESSAGE("mapping sweep (" << std::string(full ? "full" : "sample") << "): " << tally.bakes << " bakes in " << tally.seconds
                              << " s, slowest " << tally.slowest << " s (" << tally.slowestCase << "); "
                              << tally.skipped << " node × mapping pairs not taken");
    CHECK(tally.bakes > 1000);
}

namespace {

/// Extreme values for a parameter of the given kind (every value of a choice
/// or a boolean; none for names, integers and mappings).
std::vector<json> extremesFor(const ParamSpec& p) {
    const double nums[] = {3e38, -3e38, 1e-38, -1e-38, 1e-45, 0};
    std::vector<json> v;
    switch (p.kind) {
    case ParamKind::Float:
    case ParamKind::Value:
        for (double x : nums)
            if (x >= p.lo && x <= p.hi) v.push_back(x);
        break;
    case ParamKind::Texture:
    case ParamKind::FloatTexture:
        for (double x : nums) {
            v.push_back(x);
            v.push_back({{"type", "scale"}, {"tex1", {{"type", "fbm"}}}, {"tex2", x}});  // a varying extreme
        }
        break;
    case ParamKind::Range:
        for (json r : {json{0, 1e-38}, json{-3e38, 3e38}, json{1e-38, 2e-38}, json{3e38, -3e38}, json{0.5, 0.5},
                       json{-1e-45, 1e-45}, json{0, 1e-300}, json{-1e300, 1e300}})
            v.push_back(r);
        break;
    case ParamKind::Stops:
        v.push_back({{0, 0}, {1e-38, 1}});
        v.push_back({{-3e38, 0}, {3e38, 1}});
        v.push_back({{0.5, 0}, {0.5, 1}});
        v.push_back({{0, -3e38}, {1e-45, 3e38}, {2e-45, 0}});
        break;
    case ParamKind::Bool:
        v.push_back(true);
        v.push_back(false);
        break;
    case ParamKind::Enum:
        for (const std::string& c : p.choices) v.push_back(c);
        break;
    case ParamKind::Vec3:
        v.push_back({3e38, -3e38, 3e38});
        v.push_back({1e-38, 0, 0});
        v.push_back({1e-45, 1e-45, 0});
        break;
    default: break;
    }
    return v;
}

}  // namespace

TEST_CASE("sweep: every node without a mapping, each parameter and each pair of them at extreme magnitudes") {
    const Registry& reg = builtinRegistry();
    Watchdog dog;
    Tally tally;
    size_t nodes = 0;
    for (const NodeType& t : reg.textures()) {
        if (t.param("mapping")) continue;
        ++nodes;
        // Each parameter alone (q = p), then each pair, over the product of their extremes.
        for (size_t p = 0; p < t.params.size(); ++p)
            for (size_t q = p; q < t.params.size(); ++q) {
                const ParamSpec &a = t.params[p], &b = t.params[q];
                const std::vector<json> xs = extremesFor(a), ys = q == p ? std::vector<json>{nullptr} : extremesFor(b);
                for (int sf = 0; sf < int(std::size(kSurfaces)); ++sf) {
                    const json base = nodeWithRequired(t);
                    const std::string where = t.name + " on " + kSurfaceNames[sf];
                    double origin = 0;
                    try {
                        origin = bakeTimed(graphText(base, kSurfaces[sf], 0)).seconds;
                    } catch (const Error& e) {
                        FAIL(where << " at its defaults: " << e.what());
                    }
                    for (const json& x : xs)
                        for (const json& y : ys) {
                            json node = base;
                            node[a.name] = x;
                            std::string what = where + " with " + a.name + " = " + x.dump();
                            if (q != p) {
                                node[b.name] = y;
                                what += ", " + b.name + " = " + y.dump();
                            }
                            const std::string text = graphText(node, kSurfaces[sf], 0);
                            try {
                                (void)compile(testing::graphFromText(text));
                            } catch (const Error&) {
                                ++tally.skipped;  // refused with an error (an empty range, a zero direction)
                                continue;
                            }
                            check(dog, tally, what, text, origin, -HUGE_VAL, HUGE_VAL);
                        }
                }
            }
    }
    MESSAGE("parameter sweep: " << nodes << " nodes, " << tally.bakes << " bakes in " << tally.seconds
                                << " s, slowest " << tally.slowest << " s (" << tally.slowestCase << "); "
                                << tally.skipped << " values refused as errors");
    CHECK(tally.bakes > 100);
}

TEST_CASE("sweep: every number parameter of every node beyond float's range (1e39, 1e300) and at its edges") {
    // Graph numbers are doubles; a float parameter given 1e199 reached the
    // bake as +inf (the graph fuzzer's find: a constant of 1e199). Every
    // parameter taking a number, a value or a texture literal, of every
    // node, alone at each of these, on the grid and a camera view.
    const Registry& reg = builtinRegistry();
    Watchdog dog;
    Tally tally;
    const double nums[] = {1e39, -1e39, 1e300, -1e300, 3.4e38, -3.4e38, 1e-300, 1e-45};
    for (const NodeType& t : reg.textures())
        for (const ParamSpec& p : t.params) {
            if (p.kind != ParamKind::Float && p.kind != ParamKind::Value && p.kind != ParamKind::Texture &&
                p.kind != ParamKind::FloatTexture)
                continue;
            for (double x : nums)
                for (int sf = 0; sf < 2; ++sf) {
                    json node = nodeWithRequired(t);
                    node[p.name] = x;
                    const std::string text = graphText(node, kSurfaces[sf], 0);
                    try {
                        (void)compile(testing::graphFromText(text));
                    } catch (const Error&) {
                        ++tally.skipped;  // out of the parameter's range: refused with an error
                        continue;
                    }
                    char what[160];
                    std::snprintf(what, sizeof what, "%s with %s = %g on %s", t.name.c_str(), p.name.c_str(), x,
                                  kSurfaceNames[sf]);
                    check(dog, tally, what, text, 0.0, -HUGE_VAL, HUGE_VAL);  // the floor alone
                }
        }
    MESSAGE("number sweep: " << tally.bakes << " bakes in " << tally.seconds << " s; " << tally.skipped
                             << " values refused as errors");
    CHECK(tally.bakes > 100);
}

TEST_CASE("sweep: dots far out give the pattern's mean; bilerp of equal corners is that value at any (s, t)") {
    // Dots: from |s| = 2²⁴ on a float texture coordinate steps by 2 cells, so
    // no dot can be told apart; the closed form gives the pattern's mean, the
    // share of the plane the dots cover. Its value, independently: the mean
    // of the closed form over many cells near the origin, where every cell is
    // resolved (a 1024 × 1024 bake over 256 × 256 cells, the noise's period).
    auto near = testing::bakeFloat(graphText(json::parse(R"({"type": "dots", "mapping": {"type": "mapping", "kind": "uv", "uscale": 256, "vscale": 256}})"),
                                             "", 0, 1024, 1024),
                                   false, 64, 0);
    double mean = 0;
    for (float x : near) mean += x;
    mean /= double(near.size());
    for (double o : {3e7, 1e16, 3e38}) {
        INFO("offset " << o);
        auto far = testing::bakeFloat(
            graphText(json{{"type", "dots"}, {"mapping", {{"type", "mapping"}, {"kind", "uv"}, {"udelta", o}}}}, "", 0, 8, 8));
        for (float x : far) CHECK(x == doctest::Approx(mean).epsilon(0.02));
    }
    // Bilerp of four equal corners is that value everywhere (the definition:
    // the weights sum to 1), however far (s, t) is from [0, 1]².
    for (double k : {1.0, 1e19, 1e30, 3e38})
        for (double o : {0.0, 1e16, -3e38}) {
            INFO("scale " << k << ", offset " << o);
            auto v = testing::bakeFloat(graphText(
                json{{"type", "bilerp"}, {"v00", 0.25}, {"v01", 0.25}, {"v10", 0.25}, {"v11", 0.25},
                     {"mapping", {{"type", "mapping"}, {"kind", "uv"}, {"uscale", k}, {"vscale", k}, {"udelta", o}, {"vdelta", o}}}},
                "", 0, 8, 8));
            for (float x : v) CHECK(x == 0.25f);
        }
}

TEST_CASE("sweep: far out, the filtered patterns fade into their means as floats stop resolving them") {
    // A float texture coordinate is spaced 2^(k−23) at 2^k: from 2^21 a
    // quarter cell, from 2^24 two cells. The filtered paths take footprints
    // at least that wide (core/spacing.h), so a pattern's deviation from its
    // mean shrinks as the magnitude doubles, and is 0 from 2^24 on. The
    // means come from the patterns' definitions: a checkerboard and stripes
    // cover half the plane each (1/2); a float image's mean is its texels'
    // (the 4 × 4-cell checker below: 1/2); rings under a solid mapping far
    // out likewise 1/2.
    const fs::path img = testing::scratchDir("sweep_far") / "checks.exr";
    {
        std::vector<float> px(64);
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) px[size_t(y * 8 + x)] = float(((x / 2) + (y / 2)) % 2);
        auto out = OIIO::ImageOutput::create(img.string());
        OIIO::ImageSpec spec(8, 8, 1, OIIO::TypeDesc::FLOAT);
        REQUIRE(out->open(img.string(), spec));
        out->write_image(OIIO::TypeDesc::FLOAT, px.data());
        out->close();
    }
    struct Case {
        json node;
        double mean;
    };
    const Case cases[] = {
        {{{"type", "checkerboard"}}, 0.5},
        {{{"type", "stripes"}}, 0.5},
        {{{"type", "image"}, {"filename", img.string()}}, 0.5},
        {{{"type", "image"}, {"filename", img.string()}, {"filter", "trilinear"}}, 0.5},
    };
    for (const Case& c : cases) {
        double last = HUGE_VAL;
        for (int k = 18; k <= 30; ++k) {
            const double o = std::ldexp(1.0, k);
            json node = c.node;
            node["mapping"] = {{"type", "mapping"}, {"kind", "uv"}, {"uscale", 8}, {"vscale", 8}, {"udelta", o}, {"vdelta", o}};
            auto v = testing::bakeFloat(graphText(node, "", 0, 32, 32));
            double dev = 0;
            for (float x : v) dev += std::abs(x - c.mean);
            dev /= double(v.size());
            INFO(c.node.dump() << " at 2^" << k << ": mean deviation " << dev);
            CHECK(dev <= last + 1e-6);  // non-increasing as the magnitude doubles
            if (k >= 24) CHECK(dev <= 1e-6);
            last = dev;
        }
    }
    // Solid mappings hold the point in double: spaced 2^(k−52), two cells from 2^53.
    for (const char* t : {"checkerboard", "rings", "stripes"}) {
        json node = {{"type", t}};
        if (std::string(t) == "checkerboard") node["dimension"] = 3;
        if (std::string(t) == "stripes") node["axis"] = "x";
        const double o = std::ldexp(1.0, 54);
        node["mapping"] = {{"type", "mapping"}, {"kind", "solid"}, {"transform", {{{"scale", 8}}, {{"translate", {o, o, o}}}}}};
        auto v = testing::bakeFloat(graphText(node, "", 0, 16, 16));
        INFO(t);
        for (float x : v) CHECK(x == doctest::Approx(0.5).epsilon(1e-6));
    }
}

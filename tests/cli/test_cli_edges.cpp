// What a new user trips on at the command line: exit codes, options that take
// one value, numbers as given, failing before the work. Each case was seen
// failing before its fix (the issue's commands); the expected codes come
// from the documented exit-status tables (texbake --help, docs/format.md)
// and, for diff, from the installed idiff itself.

#include <doctest/doctest.h>

#include <OpenImageIO/imageio.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "cli/cli.h"
#include "helpers.h"

namespace fs = std::filesystem;
using testing::runInProcess;

namespace {

void writeFloatImage(const fs::path& p, int w, int h, int c, const std::vector<float>& px) {
    auto out = OIIO::ImageOutput::create(p.string());
    REQUIRE(out);
    OIIO::ImageSpec spec(w, h, c, p.extension() == ".png" ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT);
    REQUIRE(out->open(p.string(), spec));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    out->close();
}

/// `idiff ARGS` through the shell: its exit status.
int idiffStatus(const std::string& args) {
    const int rc = std::system(("idiff " + args + " >/dev/null 2>&1").c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

TEST_CASE("diff gives idiff's verdict and exit code: image pairs x threshold sets against the installed idiff") {
    // The verdict rule is idiff 2.4's (Debian 12's OpenImageIO 2.4.7): with
    // no pixel over -fail (or at most -allowfailures) it passes without the
    // warning tests; else FAILURE over -failpercent or -hardfail, else
    // WARNING over -warnpercent or -hardwarn. The expected codes are idiff's
    // own, run here on the same files with the same arguments.
    REQUIRE_MESSAGE(std::system("command -v idiff >/dev/null 2>&1") == 0, "idiff (openimageio-tools) is installed by scripts/install-deps.sh");
    const fs::path dir = testing::scratchDir("idiff_pairs");
    const int w = 16, h = 16;
    std::vector<float> base(w * h);
    for (int i = 0; i < w * h; ++i) base[size_t(i)] = 0.25f + 0.5f * float(i % 7) / 7.0f;
    std::vector<float> base3(size_t(w * h * 3));
    for (size_t i = 0; i < base3.size(); ++i) base3[i] = 0.1f + 0.8f * float(i % 11) / 11.0f;
    struct Pair {
        std::string name;
        int channels;
        std::string ext;
        std::function<void(std::vector<float>&)> change;
    };
    const std::vector<Pair> pairs = {
        {"same", 1, ".exr", [](std::vector<float>&) {}},
        {"one_small", 1, ".exr", [](std::vector<float>& v) { v[3] += 0.01f; }},
        {"one_large", 1, ".exr", [](std::vector<float>& v) { v[3] += 0.03f; }},
        {"one_large_five_small", 1, ".exr",
         [](std::vector<float>& v) {
             v[3] += 0.03f;
             for (int i : {10, 20, 30, 40, 50}) v[size_t(i)] += 0.01f;
         }},
        {"rgb_some", 3, ".exr",
         [](std::vector<float>& v) {
             for (int i = 0; i < 4; ++i) v[size_t(i * 31 * 3 + 1)] += 0.05f;
             for (int i = 0; i < 10; ++i) v[size_t(i * 17 * 3 + 2)] -= 0.003f;
         }},
        {"all_offset", 1, ".exr", [](std::vector<float>& v) { for (float& x : v) x += 0.002f; }},
        {"png_one_code", 3, ".png", [](std::vector<float>& v) { for (size_t i = 0; i < v.size(); i += 7) v[i] += 1.0f / 255; }},
    };
    // Each set tells one rule apart (each idiff start costs ~0.25 s of CPU,
    // so the matrix is kept to what discriminates): the defaults; warnings
    // without failures (idiff passes); allowed failures with warnings over
    // 0% and under 10%; -hardfail and -hardwarn once failures exist; a hard
    // test with no failing pixel (not made); -allowfailures; -abs/-scale/-o.
    const std::vector<std::string> sets = {
        "",
        "-warn 0.004 -fail 0.02",
        "-warn 0.004 -fail 0.02 -failpercent 2",
        "-warn 0.004 -fail 0.02 -failpercent 2 -warnpercent 10",
        "-fail 0.005 -failpercent 50 -hardfail 0.02",
        "-fail 0.001 -failpercent 50 -hardwarn 0.02",
        "-warn 0.001 -fail 0.1 -hardwarn 0.005",
        "-allowfailures 6 -warn 0.004 -fail 0.005",
        "-warn 0.004 -fail 0.008 -failpercent 0.1 -hardfail 0.5 -abs -scale 10 -o " + (dir / "d.exr").string(),
    };
    std::vector<std::pair<fs::path, fs::path>> files;
    for (const Pair& p : pairs) {
        std::vector<float> a = p.channels == 3 ? base3 : base, b = a;
        p.change(b);
        const fs::path fa = dir / (p.name + "_a" + p.ext), fb = dir / (p.name + "_b" + p.ext);
        writeFloatImage(fa, w, h, p.channels, a);
        writeFloatImage(fb, w, h, p.channels, b);
        files.push_back({fa, fb});
    }
    // idiff's answers, three processes at a time (each start ~0.3 s).
    std::vector<int> want(pairs.size() * sets.size());
    std::vector<std::thread> pool;
    std::atomic<size_t> next{0};
    for (int t = 0; t < 3; ++t)
        pool.emplace_back([&] {
            for (size_t k; (k = next++) < want.size();) {
                const auto& f = files[k / sets.size()];
                want[k] = idiffStatus(sets[k % sets.size()] + " " + f.first.string() + " " + f.second.string());
            }
        });
    for (auto& t : pool) t.join();
    int verdicts[3] = {0, 0, 0};
    for (size_t k = 0; k < want.size(); ++k) {
        const auto& f = files[k / sets.size()];
        const std::string args = sets[k % sets.size()] + " " + f.first.string() + " " + f.second.string();
        INFO("diff " << args);
        auto r = runInProcess("diff -q " + args);
        CHECK(r.status == want[k]);
        if (want[k] >= 0 && want[k] <= 2) ++verdicts[want[k]];
    }
    MESSAGE(pairs.size() << " image pairs x " << sets.size() << " threshold sets = " << want.size()
                         << " comparisons: idiff said PASS " << verdicts[0] << ", WARNING " << verdicts[1]
                         << ", FAILURE " << verdicts[2] << " times");
    // The set must tell the rules apart: every verdict occurs.
    CHECK(verdicts[0] > 0);
    CHECK(verdicts[1] > 0);
    CHECK(verdicts[2] > 0);
}

TEST_CASE("diff checks -o before comparing: an unknown format or an unwritable folder is a usage error (2)") {
    const fs::path dir = testing::scratchDir("diff_o");
    std::vector<float> a(64, 0.5f), b = a;
    for (size_t i = 0; i < 16; ++i) b[i] = 0.9f;  // 25% of the pixels: a FAILURE
    writeFloatImage(dir / "a.exr", 8, 8, 1, a);
    writeFloatImage(dir / "b.exr", 8, 8, 1, b);
    const std::string ab = (dir / "a.exr").string() + " " + (dir / "b.exr").string();
    const std::string aa = (dir / "a.exr").string() + " " + (dir / "a.exr").string();
    // A failing comparison with a diff image texbake cannot write: 2, never the warning code 1.
    auto r = runInProcess("diff " + ab + " -o " + (dir / "diff.webp").string());
    CHECK(r.status == 2);
    CHECK(r.err.find("unknown image format \".webp\"") != std::string::npos);
    CHECK(r.out.find("FAILURE") == std::string::npos);  // refused before comparing
    // Identical images and an unwritable folder: 2 as well (a file as the folder; /proc/sys takes no files).
    testing::writeFile(dir / "plain", "x");
    for (const std::string& o : {(dir / "plain" / "d.exr").string(), std::string("/proc/sys/texbake_d.exr")}) {
        INFO(o);
        r = runInProcess("diff " + aa + " -o " + o);
        CHECK(r.status == 2);
        CHECK(r.err.find("cannot be written") != std::string::npos);
    }
    CHECK(!fs::exists(dir / "diff.webp"));
    // Through the executable, as a CI gate sees it.
    auto e = testing::runExecutable("diff " + ab + " -o " + (dir / "diff.webp").string());
    CHECK(e.status == 2);
    // The exit-status table is in diff's help.
    auto help = runInProcess("diff --help");
    CHECK(help.out.find("Exit status:") != std::string::npos);
    CHECK(help.out.find("4  an image cannot be read") != std::string::npos);
}

TEST_CASE("render finds an unwritable destination and a format's size limit before the bake") {
    const fs::path dir = testing::scratchDir("early");
    testing::writeFile(dir / "g.json", R"({"version": 1, "resolution": [64, 64], "nodes": {"n": {"type": "fbm"}},
        "outputs": [{"node": "n", "file": "n.png"}]})");
    testing::writeFile(dir / "plain", "x");
    const std::string g = (dir / "g.json").string();
    // A --reference bake of 4096² at 1024 spp would take minutes: the
    // refusal must come from the check before it (its message, at once).
    for (const std::string& o : {(dir / "plain" / "sub" / "x.png").string(), std::string("/proc/sys/texbake_x.png")}) {
        INFO(o);
        const auto t0 = std::chrono::steady_clock::now();
        auto r = runInProcess("render " + g + " --reference --spp 1024 --res 4096x4096 -o " + o + " --quiet");
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        CHECK(r.status == 1);
        CHECK(r.err.find("cannot be written") != std::string::npos);
        CHECK(s < 5);
    }
    // PNG's and JPEG's own limits, in words, before the bake (libpng: 10⁶ a side, libjpeg: 65500).
    auto r = runInProcess("render " + g + " --res 1048576x1 -o " + (dir / "wide.png").string() + " --quiet");
    CHECK(r.status == 1);
    CHECK(r.err.find("PNG files are at most 1000000 pixels wide") != std::string::npos);
    r = runInProcess("render " + g + " --res 65501x2 -o " + (dir / "wide.jpg").string() + " --quiet");
    CHECK(r.status == 1);
    CHECK(r.err.find("JPEG files are at most 65500 pixels wide") != std::string::npos);
    CHECK(!fs::exists(dir / "wide.png"));
    // --res is held to /resolution's bound (an EXR 1048577 wide was accepted) and read whole (no wrap-around).
    r = runInProcess("render " + g + " --res 1048577x1 -o " + (dir / "wide.exr").string());
    CHECK(r.status == 2);
    CHECK(r.err.find("each side must be at most 1048576 pixels") != std::string::npos);
    r = runInProcess("render " + g + " --res 99999999999x2 -o " + (dir / "x.exr").string());
    CHECK(r.status == 2);
    CHECK(r.err.find("99999999999") != std::string::npos);
    CHECK(r.err.find("1215752191") == std::string::npos);
}

TEST_CASE("validate runs every check render makes before baking") {
    const fs::path dir = testing::scratchDir("validate_all");
    // Two outputs to one file: render refused it, validate said ok.
    testing::writeFile(dir / "twice.json", R"({"version": 1, "resolution": [8, 8], "nodes": {"n": {"type": "fbm"}},
        "outputs": [{"node": "n", "file": "o.png"}, {"node": "n", "file": "o.png"}]})");
    auto v = runInProcess("validate " + (dir / "twice.json").string());
    auto r = runInProcess("render " + (dir / "twice.json").string() + " --quiet");
    CHECK(v.status == 1);
    CHECK(r.status == 1);
    CHECK(v.err == r.err);  // the same function, the same words
    CHECK(v.err.find("is also written by /outputs/0") != std::string::npos);
    // An output outside the graph's folder, likewise.
    testing::writeFile(dir / "escape.json", R"({"version": 1, "resolution": [8, 8], "nodes": {"n": {"type": "fbm"}},
        "outputs": [{"node": "n", "file": "../escape.png"}]})");
    v = runInProcess("validate " + (dir / "escape.json").string());
    CHECK(v.status == 1);
    CHECK(v.err.find("outside the graph's folder") != std::string::npos);
    // And the wording: "1 output, 1 node to evaluate".
    testing::writeFile(dir / "ok.json", R"({"version": 1, "resolution": [8, 8], "nodes": {"n": {"type": "fbm"}},
        "outputs": [{"node": "n", "file": "o.png"}]})");
    v = runInProcess("validate " + (dir / "ok.json").string());
    CHECK(v.status == 0);
    CHECK(v.out.find("ok (1 output, 1 node to evaluate, 8x8)") != std::string::npos);
}

TEST_CASE("--set and --limit take one value per occurrence; a malformed one is exit 2 before the graph is read") {
    const fs::path dir = testing::scratchDir("set_one");
    testing::writeFile(dir / "base.json", R"({"version": 1, "resolution": [8, 8], "nodes": {"checks": {"type": "checkerboard"}},
        "outputs": [{"node": "checks", "file": "c.png"}]})");
    const std::string g = (dir / "base.json").string();
    // The graph after --set is the graph (was: "graphs is required").
    auto r = runInProcess("render --set checks.tex1=1 " + g + " -o " + (dir / "x.png").string() + " --quiet");
    CHECK_MESSAGE(r.status == 0, r.err);
    CHECK(fs::exists(dir / "x.png"));
    r = runInProcess("validate --limit nodes=100 --set checks.tex2=0.5 " + g + " -q");
    CHECK_MESSAGE(r.status == 0, r.err);
    // Malformed by themselves: exit 2, naming the value (was exit 1 after reading the graph).
    for (const auto& c : {std::pair<std::string, std::string>{"--set X", "--set: X: expected NODE.PARAM=JSON"},
                          {"--set checks.tex1=1e999", "the value 1e999 is not a finite number"},
                          {"--set checks.tex1=.5", "is not valid JSON; did you mean 0.5?"},
                          {"--set checks.tex1=+2", "is not valid JSON; did you mean 2?"},
                          {"--limit nodes", "--limit: nodes: expected NAME=N"},
                          {"--limit nodez=3", "unknown limit \"nodez\"; did you mean \"nodes\"?"}}) {
        INFO(c.first);
        r = runInProcess("render " + g + " " + c.first + " -o " + (dir / "y.png").string());
        CHECK(r.status == 2);
        CHECK(r.err.find(c.second) != std::string::npos);
        CHECK(r.err.find("(see texbake render --help)") != std::string::npos);
    }
    CHECK(!fs::exists(dir / "y.png"));
    // import-pbrt's --material likewise: the scene after it is the scene.
    r = runInProcess("import-pbrt --material planks " + testing::sourcePath("data/pbrt/materials.pbrt") + " -o " +
                     (dir / "planks.json").string());
    CHECK_MESSAGE(r.status == 0, r.err);
    CHECK(fs::exists(dir / "planks.json"));
}

TEST_CASE("unknown options and commands get suggestions and the command's own help; help and version work") {
    const fs::path dir = testing::scratchDir("suggest");
    testing::writeFile(dir / "base.json", R"({"version": 1, "resolution": [8, 8], "nodes": {"checks": {"type": "checkerboard"}},
        "outputs": [{"node": "checks", "file": "c.png"}]})");
    const std::string g = (dir / "base.json").string();
    for (const auto& c : {std::pair<std::string, std::string>{"--out x.png", "unknown option --out; did you mean \"-o\"?"},
                          {"--resolution 4x4", "unknown option --resolution; did you mean \"--res\"?"},
                          {"--thread 2", "unknown option --thread; did you mean \"--threads\"?"},
                          {"--outdri d", "unknown option --outdri; did you mean \"--outdir\"?"}}) {
        INFO(c.first);
        auto r = runInProcess("render " + g + " " + c.first);
        CHECK(r.status == 2);
        CHECK(r.err == "texbake: error: render: " + c.second + " (see texbake render --help)\n");
    }
    auto r = runInProcess("bake " + g);
    CHECK(r.status == 2);
    CHECK(r.err.find("unknown command \"bake\"; did you mean \"render\"?") != std::string::npos);
    r = runInProcess("help render");
    CHECK(r.status == 0);
    CHECK(r.out.find("--variants") != std::string::npos);
    r = runInProcess("help");
    CHECK(r.status == 0);
    CHECK(r.out.find("Exit status") != std::string::npos);
    r = runInProcess("help rendr");
    CHECK(r.status == 2);
    CHECK(r.err.find("did you mean \"render\"?") != std::string::npos);
    r = runInProcess("version");
    CHECK(r.status == 0);
    CHECK(r.out.rfind("texbake ", 0) == 0);
}

TEST_CASE("every malformed command line exits 2, failed work 1") {
    const fs::path dir = testing::scratchDir("exit2");
    testing::writeFile(dir / "base.json", R"({"version": 1, "resolution": [8, 8], "nodes": {"checks": {"type": "checkerboard"}},
        "outputs": [{"node": "checks", "file": "c.png"}]})");
    const std::string g = (dir / "base.json").string();
    auto r = runInProcess("render " + g + " --region 0,0,4,4 --tile 0/2 -o " + (dir / "x.png").string());
    CHECK(r.status == 2);
    CHECK(r.err.find("--region excludes --tile") != std::string::npos);
    r = runInProcess("sheet -o " + (dir / "s.png").string() + " --graph " + g);
    CHECK(r.status == 2);
    CHECK(r.err.find("--graph requires --variants") != std::string::npos);
    // Work that fails is 1: a graph that does not exist.
    r = runInProcess("render " + (dir / "nope.json").string());
    CHECK(r.status == 1);
}

TEST_CASE("probe: a fractional pixel is named as such; a one-output graph needs no --node") {
    const fs::path dir = testing::scratchDir("probe_px");
    testing::writeFile(dir / "one.json", R"({"version": 1, "resolution": [400, 300], "nodes": {"checks": {"type": "checkerboard"}},
        "outputs": [{"node": "checks", "file": "c.png"}]})");
    const std::string g = (dir / "one.json").string();
    auto r = runInProcess("probe " + g + " --pixel 200.5,150");
    CHECK(r.status == 1);
    CHECK(r.err.find("200.5 is not a whole pixel number") != std::string::npos);
    r = runInProcess("probe " + g + " --pixel 400,150");
    CHECK(r.status == 1);
    CHECK(r.err.find("is outside the 400x300 image (X from 0 to 399") != std::string::npos);
    // No --node: the one output's node; the sample as with --node (the same JSON).
    r = runInProcess("probe " + g + " --pixel 200,150");
    CHECK_MESSAGE(r.status == 0, r.err);
    auto named = runInProcess("probe " + g + " --pixel 200,150 --node checks");
    CHECK(r.out == named.out);
    CHECK(nlohmann::json::parse(r.out)["node"] == "checks");
    testing::writeFile(dir / "two.json", R"({"version": 1, "resolution": [8, 8], "nodes": {"a": {"type": "checkerboard"}, "b": {"type": "fbm"}},
        "outputs": [{"node": "a", "file": "a.png"}, {"node": "b", "file": "b.png"}]})");
    r = runInProcess("probe " + (dir / "two.json").string() + " --pixel 1,1");
    CHECK(r.status == 1);
    CHECK(r.err.find("the graph has 2 outputs; name the node to evaluate with --node NAME") != std::string::npos);
}

TEST_CASE("contact-sheet captions: short key=value pairs, cut at a character with an ellipsis, never mid-character") {
    // Before: `dots_seed0 ["dots.inside=[&` — raw JSON cut inside a byte sequence.
    using texbake::cli::ellipsized;
    using texbake::cli::shortOverrides;
    CHECK(shortOverrides(R"(["dots.inside=[1,0,0]","dots.seed=3","f.aamode=\"clamp\"","g.kind=solid"])") ==
          "dots.inside=[1,0,0] dots.seed=3 f.aamode=clamp g.kind=solid");
    CHECK(shortOverrides("[]").empty());
    CHECK(ellipsized("short", 10) == "short");
    CHECK(ellipsized("abcdefghij", 10) == "abcdefghij");
    CHECK(ellipsized("abcdefghijk", 10) == "abcdefghi…");
    // Multi-byte characters count as one and are never split: 12 × "θ" (2 bytes each).
    std::string thetas;
    for (int i = 0; i < 12; ++i) thetas += "θ";
    const std::string cut = ellipsized(thetas, 5);
    CHECK(cut == "θθθθ…");
    // The sheet itself takes the captions from the files' provenance (a render with --set).
    const fs::path dir = testing::scratchDir("sheet_captions");
    testing::writeFile(dir / "g.json", R"({"version": 1, "resolution": [16, 16], "nodes": {"dots": {"type": "dots"}},
        "outputs": [{"node": "dots", "file": "d.png"}]})");
    REQUIRE(runInProcess("render " + (dir / "g.json").string() + " --set dots.inside=[1,0,0] -o " + (dir / "d.png").string() + " --quiet").status == 0);
    CHECK(texbake::cli::shortOverrides(R"(["dots.inside=[1,0,0]"])") == "dots.inside=[1,0,0]");
    auto r = runInProcess("sheet -o " + (dir / "s.png").string() + " " + (dir / "d.png").string() + " --cell 64x64");
    CHECK_MESSAGE(r.status == 0, r.err);
}

TEST_CASE("pbrt's uscale on a texture names the mapping with the fix; a 2D period takes two numbers") {
    const fs::path dir = testing::scratchDir("uscale_hint");
    for (const char* key : {"uscale", "vscale", "udelta", "vdelta", "v1", "v2"}) {
        INFO(key);
        const std::string value = std::string(key)[0] == 'v' && std::string(key).size() == 2 ? "[1, 0, 0]" : "4";
        testing::writeFile(dir / "g.json", std::string(R"({"version": 1, "nodes": {"c": {"type": "checkerboard", ")") + key +
                                               "\": " + value + R"(}}, "outputs": [{"node": "c", "file": "c.png"}]})");
        auto r = runInProcess("validate " + (dir / "g.json").string());
        CHECK(r.status == 1);
        CHECK(r.err.find(std::string("\"") + key + "\" is a parameter of the") != std::string::npos);
        CHECK(r.err.find("\"mapping\": {\"type\": \"mapping\", \"kind\": ") != std::string::npos);
    }
    // "period": [4, 4] on dots (was: expected [x, y, z]); it means [4, 4, 0]: the same image.
    testing::writeFile(dir / "p2.json", R"({"version": 1, "resolution": [32, 32], "nodes": {"d": {"type": "dots", "period": [4, 4],
        "mapping": {"type": "mapping", "kind": "uv", "uscale": 8, "vscale": 8}}}, "outputs": [{"node": "d", "file": "d.exr", "dtype": "float"}]})");
    testing::writeFile(dir / "p3.json", R"({"version": 1, "resolution": [32, 32], "nodes": {"d": {"type": "dots", "period": [4, 4, 0],
        "mapping": {"type": "mapping", "kind": "uv", "uscale": 8, "vscale": 8}}}, "outputs": [{"node": "d", "file": "d.exr", "dtype": "float"}]})");
    auto two = testing::bakeFloat(testing::slurp(dir / "p2.json"));
    auto three = testing::bakeFloat(testing::slurp(dir / "p3.json"));
    CHECK(two == three);
    testing::writeFile(dir / "p1.json", R"({"version": 1, "nodes": {"d": {"type": "dots", "period": [4]}}, "outputs": [{"node": "d", "file": "d.png"}]})");
    auto r = runInProcess("validate " + (dir / "p1.json").string());
    CHECK(r.status == 1);
    CHECK(r.err.find("expected [x, y] or [x, y, z]") != std::string::npos);
}

TEST_CASE("wording: counts, channels, one prefix, {name} suggestions, psnr null, integer ranges, types once, sheet's formats") {
    const fs::path dir = testing::scratchDir("wording");
    std::vector<float> a(16 * 3, 0.5f), b(4 * 3, 0.5f);
    writeFloatImage(dir / "a.exr", 4, 4, 3, a);
    writeFloatImage(dir / "b.exr", 2, 2, 3, b);
    auto r = runInProcess("diff " + (dir / "a.exr").string() + " " + (dir / "b.exr").string());
    CHECK(r.status == 3);
    CHECK(r.err.find("is 4x4 with 3 channels, ") != std::string::npos);
    CHECK(r.err.find("is 2x2 with 3 channels") != std::string::npos);
    // Identical images: PSNR is infinite, given as null in JSON (was the string "inf").
    r = runInProcess("diff --json " + (dir / "a.exr").string() + " " + (dir / "a.exr").string());
    CHECK(r.status == 0);
    CHECK(nlohmann::json::parse(r.out)["psnr"].is_null());
    // Variants: one place prefix, {nme} suggests {name}, "1 variant baked".
    testing::writeFile(dir / "g.json", R"({"version": 1, "resolution": [4, 4], "nodes": {"c": {"type": "checkerboard"}},
        "outputs": [{"node": "c", "file": "c.png"}]})");
    testing::writeFile(dir / "v.jsonl", "{\"name\": \"one\", \"c.tex1\": 0.5}\n");
    r = runInProcess("render " + (dir / "g.json").string() + " --variants " + (dir / "v.jsonl").string() + " --name {nme}.png --outdir " + (dir / "o").string());
    CHECK(r.status == 1);
    const std::string line = (dir / "v.jsonl").string() + ":1:";
    CHECK(r.err.find(line + " " + line) == std::string::npos);
    CHECK(r.err.find("did you mean {name}?") != std::string::npos);
    r = runInProcess("render " + (dir / "g.json").string() + " --variants " + (dir / "v.jsonl").string() + " --outdir " + (dir / "o").string());
    CHECK(r.status == 0);
    CHECK(r.err.find("1 variant baked, 0 failed") != std::string::npos);
    // Integer bounds as integers; uv listed once among the types.
    r = runInProcess("nodes fbm --markdown");
    CHECK(r.out.find("int in [0, 64]") != std::string::npos);
    r = runInProcess("nodes zzzz");
    const size_t first = r.err.find(" uv,"), second = r.err.find(" uv,", first + 1);
    CHECK(first != std::string::npos);
    CHECK(second == std::string::npos);
    // sheet writes only what the formats table has (it wrote a .webp that render refuses).
    r = runInProcess("sheet -o " + (dir / "s.webp").string() + " " + (dir / "a.exr").string());
    CHECK(r.status != 0);
    CHECK(r.err.find("unknown image format \".webp\"") != std::string::npos);
    CHECK(!fs::exists(dir / "s.webp"));
}

TEST_CASE("--name and --format for plain renders; a variant's outputs.N.file names that output, path-safe") {
    const fs::path dir = testing::scratchDir("names");
    testing::writeFile(dir / "g.json", R"({"version": 1, "resolution": [8, 8], "nodes": {"c": {"type": "checkerboard"}, "n": {"type": "constant", "value": 0.5}},
        "outputs": [{"node": "c", "file": "maps/c.png"}, {"node": "n", "file": "n.png"}]})");
    const std::string g = (dir / "g.json").string();
    // sbsrender's --output-name: the outputs' folders kept.
    auto r = runInProcess("render " + g + " --name {graph}_{output}.{ext} --outdir " + (dir / "o1").string() + " --quiet");
    CHECK_MESSAGE(r.status == 0, r.err);
    CHECK(fs::exists(dir / "o1/maps/g_c.png"));
    CHECK(fs::exists(dir / "o1/g_n.png"));
    // maketx's --format: every output in that format, with its dtype (EXR: half).
    r = runInProcess("render " + g + " --format exr --outdir " + (dir / "o2").string() + " --quiet");
    CHECK_MESSAGE(r.status == 0, r.err);
    for (const char* f : {"o2/maps/c.exr", "o2/n.exr"}) {
        INFO(f);
        auto in = OIIO::ImageInput::open((dir / f).string());
        REQUIRE(in);
        CHECK(in->spec().format == OIIO::TypeDesc::HALF);
    }
    r = runInProcess("render " + g + " --format webp --outdir " + (dir / "o4").string());
    CHECK(r.status == 2);
    CHECK(!fs::exists(dir / "o4"));
    // A variant that sets an output's file gets that name (was base_0.exr, only the extension used);
    // one that escapes --outdir is an error (was silently flattened).
    testing::writeFile(dir / "v.jsonl", "{\"outputs.0.file\": \"ok.exr\"}\n{\"outputs.1.file\": \"../esc.png\"}\n");
    r = runInProcess("render " + g + " --variants " + (dir / "v.jsonl").string() + " --outdir " + (dir / "o3").string() + " --quiet");
    CHECK(r.status == 1);
    CHECK(fs::exists(dir / "o3/ok.exr"));
    CHECK(r.err.find("\"../esc.png\" is outside --outdir") != std::string::npos);
    CHECK(!fs::exists(dir / "esc.png"));
}

TEST_CASE("--shard K/N: all N shards of a variants batch, and of several graphs, equal the unsharded run file for file, byte for byte") {
    // Line (graph) i goes to shard i mod N: the union of the shards must be
    // the unsharded batch exactly — every file once (disjoint and complete),
    // each with the same bytes (names use the batch's own {index}).
    const fs::path dir = testing::scratchDir("shards");
    testing::writeFile(dir / "g.json", R"({"version": 1, "resolution": [16, 16], "nodes": {"d": {"type": "dots"}, "f": {"type": "fbm"}},
        "outputs": [{"node": "d", "file": "d.png"}, {"node": "f", "file": "f.exr"}]})");
    std::string lines;
    for (int i = 0; i < 7; ++i) lines += "{\"d.seed\": " + std::to_string(i) + ", \"f.seed\": " + std::to_string(10 + i) + "}\n";
    testing::writeFile(dir / "v.jsonl", lines);
    auto listing = [](const fs::path& d) {
        std::map<std::string, std::string> files;
        if (fs::exists(d))
            for (auto& e : fs::recursive_directory_iterator(d))
                if (e.is_regular_file()) files[fs::relative(e.path(), d).string()] = testing::slurp(e.path());
        return files;
    };
    const std::string g = (dir / "g.json").string(), v = (dir / "v.jsonl").string();
    REQUIRE(runInProcess("render " + g + " --variants " + v + " --outdir " + (dir / "all").string() + " --quiet").status == 0);
    const auto all = listing(dir / "all");
    CHECK(all.size() == 14);
    for (int n : {1, 3, 4}) {
        INFO(n << " shards");
        std::map<std::string, std::string> joined;
        for (int k = 0; k < n; ++k) {
            const fs::path out = dir / ("s" + std::to_string(n) + "_" + std::to_string(k));
            auto r = runInProcess("render " + g + " --variants " + v + " --outdir " + out.string() + " --quiet --shard " +
                                  std::to_string(k) + "/" + std::to_string(n));
            REQUIRE_MESSAGE(r.status == 0, r.err);
            for (auto& entry : listing(out)) {
                const std::string file = entry.first;
                CHECK_MESSAGE(joined.count(file) == 0, file << " in two shards");
                joined[file] = entry.second;
            }
        }
        CHECK(joined == all);
    }
    // Several graphs: graph i to shard i mod N.
    std::vector<std::string> graphs;
    for (int i = 0; i < 5; ++i) {
        const fs::path p = dir / ("g" + std::to_string(i) + ".json");
        testing::writeFile(p, std::string(R"({"version": 1, "resolution": [8, 8], "nodes": {"d": {"type": "dots", "seed": )") +
                                  std::to_string(i) + R"(}}, "outputs": [{"node": "d", "file": "d)" + std::to_string(i) + R"(.png"}]})");
        graphs.push_back(p.string());
    }
    std::string list;
    for (auto& p : graphs) list += " " + p;
    REQUIRE(runInProcess("render" + list + " --outdir " + (dir / "gall").string() + " --quiet").status == 0);
    std::map<std::string, std::string> joined;
    for (int k = 0; k < 2; ++k) {
        const fs::path out = dir / ("gs" + std::to_string(k));
        REQUIRE(runInProcess("render" + list + " --outdir " + out.string() + " --quiet --shard " + std::to_string(k) + "/2").status == 0);
        for (auto& [name, bytes] : listing(out)) {
            CHECK(joined.count(name) == 0);
            joined[name] = bytes;
        }
    }
    CHECK(joined == listing(dir / "gall"));
    CHECK(listing(dir / "gs0").size() == 3);  // graphs 0, 2, 4
    auto r = runInProcess("render " + g + " --variants " + v + " --shard 3/3");
    CHECK(r.status == 2);
}

TEST_CASE("provenance in every format: PNG and EXR as attributes, TIFF, .tx and JPEG in ImageDescription, HDR in a header line") {
    // Before: info said "no texbake provenance" for TIFF, JPEG, HDR and .tx.
    // Expected values: the overrides given, and OpenImageIO still reads each file.
    const fs::path dir = testing::scratchDir("provenance");
    testing::writeFile(dir / "g.json", R"({"version": 1, "resolution": [8, 8], "nodes": {"c": {"type": "checkerboard"}},
        "outputs": [{"node": "c", "file": "c.png"}, {"node": "c", "file": "c.exr"}, {"node": "c", "file": "c.tif"},
                    {"node": "c", "file": "c.tx"}, {"node": "c", "file": "c.jpg"}, {"node": "c", "file": "c.hdr"}]})");
    REQUIRE(runInProcess("render " + (dir / "g.json").string() + " --set c.tex1=0.9 --quiet").status == 0);
    for (const char* f : {"c.png", "c.exr", "c.tif", "c.tx", "c.jpg", "c.hdr"}) {
        INFO(f);
        auto r = runInProcess("info --json " + (dir / f).string());
        REQUIRE_MESSAGE(r.status == 0, r.err);
        const auto j = nlohmann::json::parse(r.out)[0];
        CHECK(j.dump().find("c.tex1=0.9") != std::string::npos);
        CHECK(j.dump().find("graph_sha1") != std::string::npos);
        auto in = OIIO::ImageInput::open((dir / f).string());
        CHECK(in);
    }
}

TEST_CASE("the octave clamp is reported: probe and render --stats give the octaves each noise node evaluated") {
    // Expected values: pbrt's clamp, n = clamp(−1 − ½·log2(max(|dp/dx|², |dp/dy|²)), 0, octaves),
    // written out here. On the 64 × 64 bake grid under a solid mapping scaled by k,
    // dp/dx = (k/64, 0, 0) and dp/dy = (0, −k/64, 0): n = −1 − log2(k/64), the same at every pixel.
    const fs::path dir = testing::scratchDir("octaves");
    for (double k : {0.01, 1.0, 4.0, 16.0, 200.0}) {
        INFO("scale " << k);
        const double want = std::clamp(-1 - std::log2(k / 64), 0.0, 8.0);
        testing::writeFile(dir / "g.json", std::string(R"({"version": 1, "resolution": [64, 64], "nodes": {"f": {"type": "fbm", "octaves": 8,
            "mapping": {"type": "mapping", "kind": "solid", "transform": [{"scale": )") + std::to_string(k) +
                                               R"(}]}}}, "outputs": [{"node": "f", "file": "f.exr"}]})");
        auto r = runInProcess("probe " + (dir / "g.json").string() + " --pixel 10,20");
        REQUIRE_MESSAGE(r.status == 0, r.err);
        const auto p = nlohmann::json::parse(r.out);
        CHECK(p["octaves"]["/nodes/f"]["asked"] == 8);
        CHECK(p["octaves"]["/nodes/f"]["evaluated"].get<double>() == doctest::Approx(want).epsilon(1e-5));
        r = runInProcess("render " + (dir / "g.json").string() + " --outdir " + (dir / "o").string() + " --stats --json --quiet");
        REQUIRE_MESSAGE(r.status == 0, r.err);
        const auto s = nlohmann::json::parse(r.out)["octaves"]["/nodes/f"];
        CHECK(s["asked"] == 8);
        CHECK(s["mean"].get<double>() == doctest::Approx(want).epsilon(1e-5));
        CHECK(s["min"].get<double>() == doctest::Approx(want).epsilon(1e-5));
        CHECK(s["max"].get<double>() == doctest::Approx(want).epsilon(1e-5));
    }
}

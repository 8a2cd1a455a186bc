// Scripts and CI workflows through the real executable: diff's verdicts and
// metrics, region renders that stitch back bit for bit, probe agreeing with
// render, provenance in written files.

#include <doctest/doctest.h>

#include <OpenImageIO/hash.h>
#include <OpenImageIO/imageio.h>

#include <nlohmann/json.hpp>

#include "helpers.h"
#include "texbake/compare.h"

namespace fs = std::filesystem;
using testing::runTexbake;

namespace {

void writeFloat(const fs::path& p, int w, int h, int c, const std::vector<float>& v) {
    auto out = OIIO::ImageOutput::create(p.string());
    OIIO::ImageSpec spec(w, h, c, OIIO::TypeDesc::FLOAT);
    REQUIRE(out->open(p.string(), spec));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, v.data()));
    out->close();
}

}  // namespace

TEST_CASE("diff: exit codes and metrics on image pairs whose differences are known") {
    fs::path dir = testing::scratchDir("diff");
    const int w = 10, h = 10;
    std::vector<float> a(w * h * 3), b;
    for (size_t i = 0; i < a.size(); ++i) a[i] = float(i % 17) / 17;
    b = a;
    b[(4 * w + 3) * 3 + 1] += 0.5f;                          // one pixel, G, +0.5
    for (int k = 0; k < 9; ++k) b[(k * w + 8) * 3] += 0.01f;  // nine pixels, R, +0.01
    writeFloat(dir / "a.exr", w, h, 3, a);
    writeFloat(dir / "b.exr", w, h, 3, b);
    writeFloat(dir / "small.exr", 4, 4, 3, std::vector<float>(48, 0));
    std::string ab = (dir / "a.exr").string() + " " + (dir / "b.exr").string();

    auto r = runTexbake("diff " + ab);
    CHECK(r.status == 2);  // ten pixels over the default 1e-6
    CHECK(r.out.find("FAILURE") != std::string::npos);
    CHECK(r.out.find("Max error  = 0.5 @ (3, 4, G)") != std::string::npos);
    CHECK(r.out.find("10 pixels (10%) over 1e-06 (fail)") != std::string::npos);
    // The verdicts are idiff 2.4's (test_cli_edges.cpp holds texbake to the
    // installed idiff): with no pixel over --fail the comparison passes and
    // the warning and hard tests are not made.
    CHECK(runTexbake("diff " + ab + " --fail 0.6 --warn 0.005").status == 0);  // ten warn, none fail: idiff passes
    CHECK(runTexbake("diff " + ab + " --fail 0.6 --warn 0.6").status == 0);
    CHECK(runTexbake("diff " + ab + " --fail 0.001 --failpercent 20").status == 1);  // 10% ≤ 20%; warnings remain
    CHECK(runTexbake("diff " + ab + " --fail 0.001 --failpercent 20 --warnpercent 20").status == 0);
    CHECK(runTexbake("diff " + ab + " --fail 0.001 --failpercent 20 --warnpercent 20 --hardfail 0.4").status == 2);
    CHECK(runTexbake("diff " + ab + " --fail 0.001 --failpercent 20 --warnpercent 20 --hardwarn 0.4").status == 1);
    CHECK(runTexbake("diff " + ab + " --fail 1 --warn 1 --hardfail 0.4").status == 0);  // none fails: no hard test
    CHECK(runTexbake("diff " + ab + " --fail 0.001 --allowfailures 10").status == 0);  // ten fail, ten allowed
    CHECK(runTexbake("diff " + ab + " --fail 0.001 --allowfailures 9").status == 2);
    CHECK(runTexbake("diff " + (dir / "a.exr").string() + " " + (dir / "small.exr").string()).status == 3);
    CHECK(runTexbake("diff " + (dir / "a.exr").string() + " " + (dir / "nope.exr").string()).status == 4);
    CHECK(runTexbake("diff " + (dir / "a.exr").string() + " " + (dir / "a.exr").string()).status == 0);

    r = runTexbake("diff " + ab + " --json -o " + (dir / "d.exr").string() + " --abs --scale 2");
    auto j = nlohmann::json::parse(r.out);
    // Mean over 300 channel values; RMS likewise (by hand from the construction).
    CHECK(j["mean_error"].get<double>() == doctest::Approx((0.5 + 9 * 0.01) / 300).epsilon(1e-4));
    CHECK(j["rms_error"].get<double>() == doctest::Approx(std::sqrt((0.25 + 9 * 1e-4) / 300)).epsilon(1e-4));
    CHECK(j["psnr"].get<double>() == doctest::Approx(20 * std::log10(1 / std::sqrt((0.25 + 9 * 1e-4) / 300))).epsilon(1e-4));
    CHECK(j["max_error_at"]["x"] == 3);
    CHECK(j["max_error_at"]["y"] == 4);
    CHECK(j["max_error_at"]["channel"] == "G");
    CHECK(j["fail_pixels"] == 10);
    CHECK(j["exit"] == 2);
    auto d = texbake::readFloatImage((dir / "d.exr").string());
    CHECK(d.values[(4 * w + 3) * 3 + 1] == doctest::Approx(1.0));  // |−0.5|·2
    CHECK(d.values[0] == 0);
}

TEST_CASE("diff: an idiff command line from a CI script works with only the program name changed") {
    fs::path dir = testing::scratchDir("diff_idiff");
    const int w = 10, h = 10;
    std::vector<float> a(w * h * 3, 0.25f), b = a;
    b[(4 * w + 3) * 3 + 1] += 0.5f;                          // one pixel, G, +0.5
    for (int k = 0; k < 9; ++k) b[(k * w + 8) * 3] += 0.01f;  // nine pixels, R, +0.01
    writeFloat(dir / "a.exr", w, h, 3, a);
    writeFloat(dir / "b.exr", w, h, 3, b);
    const std::string A = (dir / "a.exr").string(), B = (dir / "b.exr").string(), D = (dir / "d.exr").string();
    // As idiff takes it (options first, one dash): 10% of pixels over both
    // thresholds, allowed by the percentages; nothing over -hardfail 0.6.
    auto r = runTexbake("diff -fail 0.001 -failpercent 20 -warn 0.005 -warnpercent 20 -hardfail 0.6 -o " + D +
                        " -abs -scale 2 " + A + " " + B);
    CHECK(r.status == 0);
    CHECK(r.out.find("PASS") != std::string::npos);
    auto d = texbake::readFloatImage(D);
    CHECK(d.values[(4 * w + 3) * 3 + 1] == doctest::Approx(1.0));  // |−0.5|·2: -abs and -scale took effect
    // Each single-dash threshold means what its double-dash twin does.
    CHECK(runTexbake("diff -fail 0.001 -failpercent 20 -warnpercent 20 -hardfail 0.4 " + A + " " + B).status == 2);
    CHECK(runTexbake("diff -fail 0.001 -failpercent 20 -warnpercent 20 -hardwarn 0.4 " + A + " " + B).status == 1);
    CHECK(runTexbake("diff -fail 0.6 -warn 0.005 " + A + " " + B).status == 0);
    CHECK(runTexbake("diff -fail 0.001 -allowfailures 10 " + A + " " + B).status == 0);
    // idiff options texbake does not implement are refused by name, exit 2.
    for (const char* opt : {"-p", "-perceptual", "-a", "-od"}) {
        r = runTexbake(std::string("diff ") + opt + " " + A + " " + B);
        INFO(opt);
        CHECK(r.status == 2);
        CHECK(r.err.find(std::string("idiff's option ") + opt + " is not supported") != std::string::npos);
    }
}

TEST_CASE("several graphs in one process: each bakes or fails alone, a summary, exit 1 if any failed, - is stdin") {
    fs::path dir = testing::scratchDir("many");
    auto graph = [&](const std::string& name, const std::string& nodes, const std::string& file) {
        testing::writeFile(dir / name, R"({"version":1,"resolution":[16,8],"nodes":)" + nodes +
                                           R"(,"outputs":[{"node":"a","file":")" + file + R"("}]})");
        return (dir / name).string();
    };
    const std::string A = graph("a.json", R"({"a":{"type":"uv"}})", "a.png");
    const std::string B = graph("b.json", R"({"a":{"type":"checkerbord"}})", "b.png");  // an error
    const std::string C = graph("c.json", R"({"a":{"type":"fbm","mapping":{"type":"mapping","kind":"solid"}}})", "c.exr");
    auto r = runTexbake("render " + A + " " + B + " " + C + " --quiet");
    CHECK(r.status == 1);
    CHECK(r.err == "texbake: error: " + B + ": /nodes/a/type: unknown node type \"checkerbord\"; did you mean "
                   "\"checkerboard\"? (see `texbake nodes`)\n");
    CHECK(fs::exists(dir / "a.png"));
    CHECK(fs::exists(dir / "c.exr"));
    CHECK(!fs::exists(dir / "b.png"));
    r = runTexbake("render " + A + " " + B + " " + C);
    CHECK(r.err.find("2 graphs baked, 1 failed\n") != std::string::npos);
    // A graph baked in a batch has the bits it has alone.
    const std::string batchC = testing::slurp(dir / "c.exr");
    REQUIRE(runTexbake("render " + C).status == 0);
    CHECK(testing::slurp(dir / "c.exr") == batchC);
    CHECK(runTexbake("render " + A + " " + C + " --quiet").status == 0);

    r = runTexbake("validate " + A + " " + B + " " + C);
    CHECK(r.status == 1);
    CHECK(r.out == A + ": ok (1 output, 1 node to evaluate, 16x8)\n" + C +
                       ": ok (1 output, 1 node to evaluate, 16x8)\n");
    CHECK(r.err.find("2 graphs valid, 1 failed\n") != std::string::npos);
    CHECK(runTexbake("validate " + A + " " + C).status == 0);

    // Two graphs naming one file: refused before anything is written.
    fs::remove(dir / "a.png");
    const std::string A2 = graph("a2.json", R"({"a":{"type":"uv"}})", "a.png");
    r = runTexbake("render " + A + " " + A2 + " --quiet");
    CHECK(r.status == 1);
    CHECK(r.err == "texbake: error: " + A2 + ": /outputs/0/file: writes " + (dir / "a.png").string() + ", as " + A +
                       " does (use --outdir per graph)\n");
    CHECK(!fs::exists(dir / "a.png"));
    // -o names one file, so it takes one graph.
    CHECK(runTexbake("render " + A + " " + C + " -o x.png").status == 1);

    // "-": the graph on standard input; relative paths from the current folder.
    auto piped = [&](const std::string& from, const std::string& args) {
        const std::string cmd = "cd " + dir.string() + " && cat " + from + " | " + TEXBAKE_EXE + " " + args + " > out.txt 2> err.txt";
        int rc = std::system(cmd.c_str());
        return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    };
    const auto fileC = texbake::readFloatImage((dir / "c.exr").string());
    fs::remove(dir / "c.exr");
    CHECK(piped(C, "render -") == 0);
    CHECK(texbake::readFloatImage((dir / "c.exr").string()).values == fileC.values);  // provenance says <stdin>
    CHECK(piped(C, "validate -") == 0);
    CHECK(testing::slurp(dir / "out.txt") == "<stdin>: ok (1 output, 1 node to evaluate, 16x8)\n");
    CHECK(piped(B, "validate -") == 1);
    CHECK(testing::slurp(dir / "err.txt").rfind("texbake: error: <stdin>: /nodes/a/type: unknown node type", 0) == 0);
    CHECK(piped(C, "render - -") == 1);
    CHECK(testing::slurp(dir / "err.txt") == "texbake: error: -: standard input can be read once; give - only once\n");
}

TEST_CASE("region and tile renders stitch back into the whole bake, bit for bit") {
    fs::path dir = testing::scratchDir("region");
    std::string g = testing::sourcePath("data/examples/marble_sphere.json");
    REQUIRE(runTexbake("render " + g + " --res 96x80 -o " + (dir / "whole.exr").string()).status == 0);
    std::string parts;
    for (int k = 0; k < 3; ++k) {
        std::string p = (dir / ("tile" + std::to_string(k) + ".exr")).string();
        REQUIRE(runTexbake("render " + g + " --res 96x80 --tile " + std::to_string(k) + "/3 -o " + p).status == 0);
        parts += " " + p;
    }
    // An odd window too, stitched from two regions that split it unevenly.
    REQUIRE(runTexbake("stitch -o " + (dir / "stitched.exr").string() + parts).status == 0);
    auto whole = texbake::readFloatImage((dir / "whole.exr").string());
    auto stitched = texbake::readFloatImage((dir / "stitched.exr").string());
    CHECK(whole.values == stitched.values);
    REQUIRE(runTexbake("render " + g + " --res 96x80 --region 13,7,61,45 -o " + (dir / "r.exr").string()).status == 0);
    auto r = texbake::readFloatImage((dir / "r.exr").string());
    REQUIRE(r.width == 48);
    REQUIRE(r.height == 38);
    bool same = true;
    for (int y = 0; y < 38; ++y)
        for (int x = 0; x < 48; ++x)
            for (int c = 0; c < 3; ++c)
                same &= r.values[(size_t(y) * 48 + x) * 3 + c] == whole.values[(size_t(y + 7) * 96 + x + 13) * 3 + c];
    CHECK(same);
    auto bad = runTexbake("render " + g + " --region 0,0,9999,10 -o " + (dir / "x.exr").string());
    CHECK(bad.status == 1);
    CHECK(bad.err == "texbake: error: --region: the region must lie inside the 384x384 image and be non-empty\n");
    auto missing = runTexbake("stitch -o " + (dir / "s2.exr").string() + " " + (dir / "tile0.exr").string());
    CHECK(missing.status == 1);
    CHECK(missing.err.find("pixels of the 96x80 image are in no part") != std::string::npos);

    // Provenance: the stitched file says what the whole bake says (graph,
    // hash, overrides, node, full size), and carries no region.
    auto info = [&](const fs::path& f) { return nlohmann::json::parse(runTexbake("info --json " + f.string()).out)[0]["texbake"]; };
    nlohmann::json pw = info(dir / "whole.exr"), ps = info(dir / "stitched.exr");
    for (const char* key : {"graph", "graph_sha1", "overrides", "node", "full_size", "version"}) {
        INFO(key);
        CHECK(ps.contains(key));
        CHECK(ps[key] == pw[key]);
    }
    CHECK(!ps.contains("region"));
    // Parts of another bake are refused, naming what differs; nothing is written.
    const std::string t2 = (dir / "tile2.exr").string();
    const std::string other = (dir / "other1.exr").string();
    REQUIRE(runTexbake("render " + g + " --res 96x80 --tile 1/3 --set marble.scale=7 -o " + other).status == 0);
    auto mixed = runTexbake("stitch -o " + (dir / "s3.exr").string() + " " + (dir / "tile0.exr").string() + " " + other + " " + t2);
    CHECK(mixed.status == 1);
    CHECK(mixed.err == "texbake: error: " + other + ": is not a part of the same bake as " + (dir / "tile0.exr").string() +
                           ": its overrides is [\"marble.scale=7\"], the first part's []\n");
    fs::path changed = dir / "changed.json";
    testing::writeFile(changed, testing::slurp(g) + "\n");  // the same graph but one byte: another hash
    const std::string cp = (dir / "changed1.exr").string();
    REQUIRE(runTexbake("render " + changed.string() + " --res 96x80 --tile 1/3 -o " + cp).status == 0);
    mixed = runTexbake("stitch -o " + (dir / "s3.exr").string() + " " + (dir / "tile0.exr").string() + " " + cp + " " + t2);
    CHECK(mixed.status == 1);
    CHECK(mixed.err.rfind("texbake: error: " + cp + ": is not a part of the same bake as " + (dir / "tile0.exr").string() +
                              ": its graph_sha1 is ", 0) == 0);
    CHECK(!fs::exists(dir / "s3.exr"));
}

TEST_CASE("probe --pixel returns exactly the value a float render writes at that pixel") {
    fs::path dir = testing::scratchDir("probe");
    for (const char* example : {"marble_sphere", "image_plane_ewa", "checker_plane_supersample", "wood_cylinder"}) {
        std::string g = testing::sourcePath(std::string("data/examples/") + example + ".json");
        fs::path out = dir / (std::string(example) + ".exr");
        nlohmann::json graph = nlohmann::json::parse(testing::slurp(g));
        std::string node = graph["outputs"][0]["node"];
        testing::writeFile(dir / "g.json", [&] {
            graph["outputs"] = {{{"node", node}, {"file", out.string()}, {"dtype", "float"}}};
            std::string text = graph.dump();
            // Keep image paths valid from the scratch folder.
            for (size_t at; (at = text.find("../images/")) != std::string::npos;)
                text.replace(at, 10, testing::sourcePath("data/images/"));
            return text;
        }());
        REQUIRE(runTexbake("render " + (dir / "g.json").string() + " --res 64x48").status == 0);
        auto img = texbake::readFloatImage(out.string());
        for (auto xy : {std::pair{0, 0}, {31, 20}, {63, 47}, {17, 40}}) {
            const int x = xy.first, y = xy.second;
            auto r = runTexbake("probe " + (dir / "g.json").string() + " --res 64x48 --node " + node + " --pixel " +
                                std::to_string(x) + "," + std::to_string(y));
            REQUIRE(r.status == 0);
            auto j = nlohmann::json::parse(r.out);
            INFO(std::string(example) << " pixel " << x << "," << y);
            for (int c = 0; c < img.channels; ++c) {
                float probed = j["value"].is_array() ? j["value"][c].get<float>() : j["value"].get<float>();
                CHECK(probed == img.values[(size_t(y) * 64 + x) * img.channels + c]);
            }
        }
    }
}

TEST_CASE("written EXR and PNG files carry texbake's provenance, and info prints it") {
    fs::path dir = testing::scratchDir("provenance");
    std::string g = testing::sourcePath("data/examples/bilerp.json");
    REQUIRE(runTexbake("render " + g + " --outdir " + dir.string() + " --set ramp.v00=[0,0,0] --set ramp.v11=0.5").status == 0);
    std::string text = testing::slurp(g);
    std::string sha = OIIO::SHA1::digest(text.data(), text.size());
    for (const char* f : {"bilerp.png", "bilerp.exr"}) {
        auto r = runTexbake("info --json " + (dir / f).string());
        REQUIRE(r.status == 0);
        auto all = nlohmann::json::parse(r.out);
        INFO(f);
        // Always an array (one object per file), overrides as JSON, not a string of it.
        REQUIRE(all.is_array());
        REQUIRE(all.size() == 1);
        auto j = all[0];
        CHECK(j["texbake"]["graph_sha1"] == sha);
        CHECK(j["texbake"]["overrides"] == nlohmann::json::array({"ramp.v00=[0,0,0]", "ramp.v11=0.5"}));
        CHECK(j["texbake"]["node"] == "ramp");
        CHECK(j["texbake"]["version"] == "0.1.0");
        CHECK(j["width"] == 256);
    }
    // The same graph gives the same file bytes: no time stamp unless SOURCE_DATE_EPOCH.
    fs::path again = testing::scratchDir("provenance2");
    REQUIRE(runTexbake("render " + g + " --outdir " + again.string() + " --set ramp.v00=[0,0,0] --set ramp.v11=0.5").status == 0);
    CHECK(testing::slurp(dir / "bilerp.png") == testing::slurp(again / "bilerp.png"));
}

#include "schema_validator.h"

TEST_CASE("texbake schema accepts every graph in data/ and rejects broken ones") {
    auto r = runTexbake("schema");
    REQUIRE(r.status == 0);
    testing::SchemaValidator v(nlohmann::json::parse(r.out));
    int graphs = 0;
    for (auto& e : fs::recursive_directory_iterator(testing::sourcePath("data"))) {
        if (e.path().extension() != ".json") continue;
        INFO(e.path().string());
        CHECK(v.validate(nlohmann::json::parse(testing::slurp(e.path()))) == "");
        ++graphs;
    }
    CHECK(graphs >= 20);
    const char* broken[] = {
        R"({"version": 1, "nodes": {"c": {"type": "checkerboard", "aamode": "closedfrom"}}, "outputs": []})",
        R"({"version": 1, "nodes": {"c": {"type": "checkerboard", "tex3": 1}}, "outputs": []})",
        R"({"version": 1, "nodes": {"c": {"type": "checkerbord"}}, "outputs": []})",
        R"({"version": 1, "nodes": {"c": {"type": "mix", "tex1": true}}, "outputs": []})",
        R"({"version": 1, "nodes": {"m": {"type": "mapping", "kind": "uv", "uscale": "8"}}, "outputs": []})",
        R"({"version": 2, "nodes": {}, "outputs": []})",
        R"({"version": 1, "resolutoin": [4, 4]})",
        R"({"version": 1, "outputs": [{"node": "a"}]})",
        R"({"version": 1, "nodes": {"i": {"type": "image"}}})",
        R"({"version": 1, "outputs": [{"channels": ["a", "b", "c", "d", "e"], "file": "x.png"}]})",
        R"({"version": 1, "outputs": [{"node": "a", "channels": ["a"], "file": "x.png"}]})",
        R"({"version": 1, "outputs": [{"layers": {"h": {"node": "h", "dtype": "uint8"}}, "file": "x.exr"}]})",
        R"({"version": 1, "outputs": [{"node": "a", "file": "x.tx", "wrap": "repeat"}]})",
    };
    for (const char* b : broken) {
        INFO(b);
        CHECK(v.validate(nlohmann::json::parse(b)) != "");
    }
}

TEST_CASE("a 20-variant batch with one bad line bakes the other 19, reports the line, and exits 1") {
    fs::path dir = testing::scratchDir("variants");
    std::string lines;
    for (int i = 0; i < 20; ++i) {
        if (i == 13) lines += R"({"checks.aamode": "closedfrom"})" "\n";
        else lines += R"({"checks.tex1": [)" + std::to_string(i / 19.0) + R"(, 0.5, 0.5], "name": "v)" + std::to_string(i) + "\"}\n";
    }
    testing::writeFile(dir / "v.jsonl", lines);
    auto r = runTexbake("render " + testing::sourcePath("data/examples/checker_plane_closedform.json") +
                        " --res 32x24 --variants " + (dir / "v.jsonl").string() + " --outdir " + dir.string());
    CHECK(r.status == 1);
    CHECK(r.err.find((dir / "v.jsonl").string() + ":14: ") != std::string::npos);
    CHECK(r.err.find("/nodes/checks/aamode: unknown value \"closedfrom\"") != std::string::npos);
    CHECK(r.err.find("19 variants baked, 1 failed") != std::string::npos);
    int pngs = 0;
    for (auto& e : fs::directory_iterator(dir)) pngs += e.path().extension() == ".png";
    CHECK(pngs == 19);
    CHECK(fs::exists(dir / "v0.png"));
    CHECK(fs::exists(dir / "v19.png"));
    CHECK(!fs::exists(dir / "v13.png"));
    // The variants differ where they should: v0 and v19 have other tex1 colours.
    CHECK(testing::slurp(dir / "v0.png") != testing::slurp(dir / "v19.png"));
    // A name template with the graph and the index.
    testing::writeFile(dir / "two.jsonl", "{\"checks.aamode\": \"none\"}\n{\"checks.aamode\": \"supersample\"}\n");
    r = runTexbake("render " + testing::sourcePath("data/examples/checker_plane_closedform.json") + " --res 32x24 --variants " +
                   (dir / "two.jsonl").string() + " --outdir " + dir.string() + " --name {graph}_{index}.exr");
    CHECK(r.status == 0);
    CHECK(fs::exists(dir / "checker_plane_closedform_0.exr"));
    CHECK(fs::exists(dir / "checker_plane_closedform_1.exr"));
}

TEST_CASE("sheet lays variants baked on the fly and files into one captioned image") {
    fs::path dir = testing::scratchDir("sheet");
    testing::writeFile(dir / "v.jsonl", "{\"dots.seed\": 1, \"name\": \"one\"}\n{\"dots.seed\": 2}\n{\"dots.seed\": 3}\n");
    auto r = runTexbake("sheet -o " + (dir / "s.png").string() + " --graph " + testing::sourcePath("data/examples/dots_bake.json") +
                        " --variants " + (dir / "v.jsonl").string() + " --cell 64x64 --columns 2 " +
                        testing::sourcePath("tests/golden/bilerp.png"));
    REQUIRE(r.status == 0);
    auto s = texbake::readFloatImage((dir / "s.png").string());
    // 2 columns × 2 rows of 64² cells, 8 px padding, 18 px captions.
    CHECK(s.width == 2 * (64 + 8) + 8);
    CHECK(s.height == 2 * (64 + 18 + 8) + 8);
}

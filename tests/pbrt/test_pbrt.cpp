// import-pbrt: pbrt scene snippets (pbrt-v3 and v4 spellings) against
// hand-written texbake graphs of the same textures. The expected graphs are
// written from pbrt's definitions (pbrt-v3 and v4 source and the book): which
// parameter means what, pbrt's defaults, the transform a 3D texture sees
// (v4: the inverse of the current transform; v3: the current transform
// itself, as v3's IdentityMapping3D(tex2world) applies it), pbrt's swapped
// dots, and pbrt's point-sampled 3D checkerboard.

#include <doctest/doctest.h>

#include <cmath>
#include <functional>

#include <OpenImageIO/imageio.h>

#include "texbake/registry.h"
#include "helpers.h"
#include "texbake/error.h"
#include "texbake/pbrt.h"

namespace fs = std::filesystem;

namespace {

const int kRes = 24;

fs::path sceneDir() {
    static fs::path d = testing::scratchDir("pbrt");
    return d;
}

/// Writes `text` as scene.pbrt (and `extra` files), imports it at kRes² with
/// image paths relative to the temp folder (where bakeFloat reads graphs).
texbake::PbrtImport importText(const std::string& text, texbake::PbrtImportOptions o = {},
                               const std::vector<std::pair<std::string, std::string>>& extra = {}) {
    for (auto& [name, body] : extra) {
        fs::create_directories((sceneDir() / name).parent_path());
        testing::writeFile(sceneDir() / name, body);
    }
    testing::writeFile(sceneDir() / "scene.pbrt", text);
    o.width = o.height = kRes;
    o.graphDir = fs::temp_directory_path();
    return texbake::importPbrt(sceneDir() / "scene.pbrt", o);
}

std::vector<float> bakeImported(const std::string& text, texbake::PbrtImportOptions o = {}) {
    return testing::bakeFloat(importText(text, o).graph.dump());
}

/// A graph of one node (and its helpers), baked at kRes².
std::vector<float> bakeHand(const std::string& nodes, const std::string& node) {
    return testing::bakeFloat(R"({"version": 1, "resolution": [)" + std::to_string(kRes) + "," + std::to_string(kRes) +
                              R"(], "nodes": {)" + nodes + R"(}, "outputs": [{"node": ")" + node +
                              R"(", "file": "x.exr"}]})");
}

double maxDiff(const std::vector<float>& a, const std::vector<float>& b) {
    REQUIRE(a.size() == b.size());
    double m = 0;
    for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::fabs(double(a[i]) - b[i]));
    return m;
}

std::string importError(const std::string& text, texbake::PbrtImportOptions o = {},
                        const std::vector<std::pair<std::string, std::string>>& extra = {}) {
    try {
        importText(text, o, extra);
    } catch (const texbake::Error& e) {
        return e.what();
    }
    return "(no error)";
}

const std::string kV4 = "WorldBegin\n";

std::vector<float> pixels(const fs::path& p) {
    auto in = OIIO::ImageInput::open(p.string());
    REQUIRE(in);
    const OIIO::ImageSpec& spec = in->spec();
    std::vector<float> v(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
    REQUIRE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, v.data()));
    return v;
}

}  // namespace

TEST_CASE("import-pbrt: each procedural class bakes exactly as the hand-written texbake graph of pbrt's texture") {
    struct Case {
        const char* what;
        std::string pbrt, nodes, node;
        double tolerance = 0;  // 0: bit for bit
    };
    const std::vector<Case> cases = {
        {"constant (v4 spectrum)",
         kV4 + R"(Texture "t" "spectrum" "constant" "rgb value" [0.2 0.4 0.6]
                  Material "diffuse" "texture reflectance" "t")",
         R"("t": {"type": "constant", "value": [0.2, 0.4, 0.6]})", "t"},
        {"scale (v4 tex and scale) of a checkerboard",
         kV4 + R"(Texture "c" "spectrum" "checkerboard" "float uscale" [4] "float vscale" [4]
                  Texture "t" "spectrum" "scale" "texture tex" "c" "float scale" [0.5]
                  Material "diffuse" "texture reflectance" "t")",
         R"("c": {"type": "checkerboard", "tex1": [1,1,1], "tex2": [0,0,0],
                  "mapping": {"type": "mapping", "kind": "uv", "uscale": 4, "vscale": 4}},
            "t": {"type": "scale", "tex1": "c", "tex2": 0.5})",
         "t"},
        {"scale (v3 tex1 and tex2, color)",
         R"(WorldBegin Texture "t" "color" "scale" "color tex1" [0.5 1 2] "color tex2" [0.25 0.5 0.5]
            Material "matte" "texture Kd" "t" WorldEnd)",
         R"("t": {"type": "scale", "tex1": [0.5, 1, 2], "tex2": [0.25, 0.5, 0.5]})", "t"},
        {"mix with an fbm amount",
         kV4 + R"(Texture "a" "float" "fbm" "integer octaves" [5]
                  Texture "t" "spectrum" "mix" "rgb tex1" [1 0 0] "rgb tex2" [0 0 1] "texture amount" "a"
                  Material "diffuse" "texture reflectance" "t")",
         R"("a": {"type": "fbm", "variant": "pbrt", "octaves": 5, "roughness": 0.5},
            "t": {"type": "mix", "tex1": [1, 0, 0], "tex2": [0, 0, 1], "amount": "a"})",
         "t"},
        {"bilerp with a uv mapping",
         kV4 + R"(Texture "t" "float" "bilerp" "float v00" 0.1 "float v01" 0.9 "float v10" 0.3 "float v11" 0.5
                  "float uscale" [2] "float udelta" [-0.5] "float vdelta" [0.25]
                  Material "conductor" "texture roughness" "t")",
         R"("t": {"type": "bilerp", "v00": 0.1, "v01": 0.9, "v10": 0.3, "v11": 0.5,
                  "mapping": {"type": "mapping", "kind": "uv", "uscale": 2, "udelta": -0.5, "vdelta": 0.25}})",
         "t"},
        {"checkerboard 2D, v3 aamode none",
         R"(WorldBegin Texture "t" "float" "checkerboard" "string aamode" "none" "float uscale" [7] "float vscale" [3]
            Material "matte" "texture sigma" "t" WorldEnd)",
         R"("t": {"type": "checkerboard", "tex1": 1, "tex2": 0, "aamode": "none",
                  "mapping": {"type": "mapping", "kind": "uv", "uscale": 7, "vscale": 3}})",
         "t"},
        {"checkerboard 3D under Scale (v4: texture space is the inverse of the transform; pbrt point-samples it)",
         R"(WorldBegin AttributeBegin Scale 0.125 0.125 1
            Texture "t" "float" "checkerboard" "integer dimension" [3] "float tex1" [0.25] "float tex2" [0.75]
            AttributeEnd
            Material "conductor" "texture roughness" "t")",
         R"("t": {"type": "checkerboard", "dimension": 3, "tex1": 0.25, "tex2": 0.75, "aamode": "none",
                  "mapping": {"type": "mapping", "kind": "solid", "transform": [{"scale": [8, 8, 1]}]}})",
         "t"},
        {"checkerboard 3D under Scale (v3: the transform itself)",
         R"(WorldBegin AttributeBegin Scale 8 8 1
            Texture "t" "float" "checkerboard" "integer dimension" [3]
            AttributeEnd
            Material "matte" "texture sigma" "t" WorldEnd)",
         R"("t": {"type": "checkerboard", "dimension": 3, "tex1": 1, "tex2": 0, "aamode": "none",
                  "mapping": {"type": "mapping", "kind": "solid", "transform": [{"scale": [8, 8, 1]}]}})",
         "t"},
        {"dots: pbrt draws \"inside\" between the dots",
         kV4 + R"(Texture "t" "spectrum" "dots" "rgb inside" [1 0 0] "rgb outside" [0 0 1]
                  "float uscale" [6] "float vscale" [6]
                  Material "diffuse" "texture reflectance" "t")",
         R"("t": {"type": "dots", "variant": "pbrt", "inside": [0, 0, 1], "outside": [1, 0, 0],
                  "mapping": {"type": "mapping", "kind": "uv", "uscale": 6, "vscale": 6}})",
         "t"},
        {"fbm under Translate (v4)",
         R"(WorldBegin Translate 3 -2 0.5 Texture "t" "float" "fbm" "integer octaves" [6] "float roughness" [0.6]
            Material "conductor" "texture roughness" "t")",
         R"("t": {"type": "fbm", "variant": "pbrt", "octaves": 6, "roughness": 0.6,
                  "mapping": {"type": "mapping", "kind": "solid", "transform": [{"translate": [-3, 2, -0.5]}]}})",
         "t"},
        {"fbm under Rotate (v4: the inverse rotation)",
         R"(WorldBegin Rotate 30 0 0 1 Scale 0.25 0.25 0.25 Texture "t" "float" "fbm"
            Material "conductor" "texture roughness" "t")",
         R"("t": {"type": "fbm", "variant": "pbrt",
                  "mapping": {"type": "mapping", "kind": "solid",
                              "transform": [{"rotate": {"angle": -30, "axis": [0, 0, 1]}}, {"scale": 4}]}})",
         "t", 2e-5},
        {"wrinkled",
         kV4 + R"(Texture "t" "float" "wrinkled" "integer octaves" [4] "float roughness" [0.7]
                  Material "conductor" "texture roughness" "t")",
         R"("t": {"type": "wrinkled", "variant": "pbrt", "octaves": 4, "roughness": 0.7})", "t"},
        {"windy under Scale (v4)",
         R"(WorldBegin Scale 0.1 0.1 0.1 Texture "t" "float" "windy" Material "conductor" "texture roughness" "t")",
         R"("t": {"type": "windy", "variant": "pbrt",
                  "mapping": {"type": "mapping", "kind": "solid", "transform": [{"scale": 10}]}})",
         "t", 1e-6},
        {"marble",
         kV4 + R"(Texture "t" "spectrum" "marble" "float scale" [6] "float variation" [0.4] "integer octaves" [5]
                  Material "diffuse" "texture reflectance" "t")",
         R"("t": {"type": "marble", "variant": "pbrt", "scale": 6, "variation": 0.4, "octaves": 5, "roughness": 0.5})",
         "t"},
        {"uv (v3)",
         R"(WorldBegin Texture "t" "color" "uv" "float uscale" [3] "float vscale" [2]
            Material "matte" "texture Kd" "t" WorldEnd)",
         R"("t": {"type": "uv", "mapping": {"type": "mapping", "kind": "uv", "uscale": 3, "vscale": 2}})", "t"},
        {"planar mapping under Translate (v4 maps the texture-space point: s = v1 · (p − (1, 0, 0)))",
         R"(WorldBegin Translate 1 0 0
            Texture "t" "float" "checkerboard" "string mapping" "planar" "vector3 v1" [4 0 0] "vector3 v2" [0 4 0]
            Material "conductor" "texture roughness" "t")",
         R"("t": {"type": "checkerboard", "tex1": 1, "tex2": 0,
                  "mapping": {"type": "mapping", "kind": "planar", "v1": [4, 0, 0], "v2": [0, 4, 0], "udelta": -4}})",
         "t"},
        {"planar mapping (v3: the world point, no transform)",
         R"(WorldBegin Translate 1 0 0
            Texture "t" "float" "checkerboard" "string mapping" "planar" "vector v1" [4 0 0] "vector v2" [0 4 0]
            Material "matte" "texture sigma" "t" WorldEnd)",
         R"("t": {"type": "checkerboard", "tex1": 1, "tex2": 0,
                  "mapping": {"type": "mapping", "kind": "planar", "v1": [4, 0, 0], "v2": [0, 4, 0]}})",
         "t"},
        {"spherical mapping under Translate (texture space = the inverse transform, v3 and v4)",
         R"(WorldBegin Translate 0.5 0.5 -1
            Texture "t" "spectrum" "checkerboard" "string mapping" "spherical"
            Material "diffuse" "texture reflectance" "t")",
         R"("t": {"type": "checkerboard", "tex1": [1,1,1], "tex2": [0,0,0],
                  "mapping": {"type": "mapping", "kind": "spherical", "transform": [{"translate": [-0.5, -0.5, 1]}]}})",
         "t"},
        {"a uv mapping ignores the transform, even a singular one",
         R"(WorldBegin Scale 0 1 1 Texture "t" "float" "checkerboard" "float uscale" [5]
            Material "conductor" "texture roughness" "t")",
         R"("t": {"type": "checkerboard", "tex1": 1, "tex2": 0,
                  "mapping": {"type": "mapping", "kind": "uv", "uscale": 5}})",
         "t"},
        {"cylindrical mapping",
         kV4 + R"(Texture "t" "float" "bilerp" "string mapping" "cylindrical" Material "conductor" "texture roughness" "t")",
         R"("t": {"type": "bilerp", "v00": 0, "v01": 1, "v10": 0, "v11": 1,
                  "mapping": {"type": "mapping", "kind": "cylindrical"}})",
         "t"},
    };
    for (const Case& c : cases) {
        INFO(std::string(c.what));
        const double d = maxDiff(bakeImported(c.pbrt), bakeHand(c.nodes, c.node));
        CHECK(d <= c.tolerance);
    }
}

TEST_CASE("import-pbrt: imagemap parameters (v4 and v3 spellings) reach the image node") {
    const fs::path img = sceneDir() / "textures" / "checker.png";
    fs::create_directories(img.parent_path());
    fs::copy_file(testing::sourcePath("data/images/checker.png"), img, fs::copy_options::overwrite_existing);
    const std::string hand = R"("t": {"type": "image", "filename": ")" + img.string() + R"(", )";
    struct Case {
        const char* what;
        std::string pbrt, nodes;
    };
    const std::vector<Case> cases = {
        {"v4 defaults: bilinear, the file's own encoding",
         kV4 + R"(Texture "t" "spectrum" "imagemap" "string filename" "textures/checker.png" "float uscale" [3]
                  Material "diffuse" "texture reflectance" "t")",
         hand + R"("filter": "bilinear", "level": "pbrt-v4", "mapping": {"type": "mapping", "kind": "uv", "uscale": 3}})"},
        {"v4 filter, wrap, scale, invert, encoding",
         kV4 + R"(Texture "t" "float" "imagemap" "string filename" "textures/checker.png" "string filter" "trilinear"
                  "string wrap" "clamp" "float scale" [2] "bool invert" true "string encoding" "gamma 2.2"
                  "float udelta" [0.3]
                  Material "conductor" "texture roughness" "t")",
         // A float texture of an RGB file: pbrt-v4's trilinear reads the mean
         // (the next test checks the values themselves).
         hand + R"("filter": "trilinear", "wrap": "clamp", "scale": 2, "invert": true, "encoding": "gamma 2.2",
                   "channel": "mean-or-alpha", "level": "pbrt-v4", "mapping": {"type": "mapping", "kind": "uv", "udelta": 0.3}})"},
        {"v3 defaults: EWA",
         R"(WorldBegin Texture "t" "color" "imagemap" "string filename" "textures/checker.png" "float vscale" [2]
            Material "matte" "texture Kd" "t" WorldEnd)",
         hand + R"("filter": "ewa", "mapping": {"type": "mapping", "kind": "uv", "vscale": 2}})"},
        {"v3 trilinear and gamma as strings, maxanisotropy",
         R"(WorldBegin Texture "t" "color" "imagemap" "string filename" "textures/checker.png"
            "bool trilinear" "true" "bool gamma" "false" "float maxanisotropy" [4] "string wrap" "black"
            Material "matte" "texture Kd" "t" WorldEnd)",
         hand + R"("filter": "trilinear", "level": "pbrt-v3", "encoding": "linear", "maxanisotropy": 4, "wrap": "black"})"},
    };
    for (const Case& c : cases) {
        INFO(std::string(c.what));
        CHECK(maxDiff(bakeImported(c.pbrt), bakeHand(c.nodes, "t")) == 0);
    }
    // The importer takes the image node's own filters and wraps (its lists
    // are the registry's): each, by pbrt-v4's spelling, bakes as the hand
    // graph naming it. A choice added to the node reaches the importer here.
    for (const texbake::ParamSpec& spec : texbake::builtinRegistry().texture("image")->params) {
        if (spec.name != "filter" && spec.name != "wrap") continue;
        for (const std::string& choice : spec.choices) {
            INFO(spec.name << " " << choice);
            const std::string pbrt = kV4 + R"(Texture "t" "spectrum" "imagemap" "string filename" "textures/checker.png"
                "float uscale" [3] "string )" + spec.name + R"(" ")" + choice + R"(" Material "diffuse" "texture reflectance" "t")";
            const std::string filter = spec.name == "filter" ? choice : "bilinear";
            std::string nodes = hand + R"("filter": ")" + filter + R"(", )" +
                                (filter == "ewa" ? "" : R"("level": "pbrt-v4", )") +
                                (spec.name == "wrap" ? R"("wrap": ")" + choice + R"(", )" : "") +
                                R"("mapping": {"type": "mapping", "kind": "uv", "uscale": 3}})";
            CHECK(maxDiff(bakeImported(pbrt), bakeHand(nodes, "t")) == 0);
        }
    }
    // pbrt decodes every PNG as sRGB unless told otherwise, 16-bit ones too
    // (texbake's own default for 16 bits is linear); other formats linear.
    const fs::path grey16 = sceneDir() / "textures" / "grey16.png", grey8tif = sceneDir() / "textures" / "grey8.tif";
    testing::writeFile(sceneDir() / "make.json",
                       R"({"version": 1, "resolution": [16, 16], "nodes": {"r": {"type": "bilerp"}},
                           "outputs": [{"node": "r", "file": "textures/grey16.png", "dtype": "uint16", "encoding": "linear"},
                                       {"node": "r", "file": "textures/grey8.tif", "dtype": "uint8", "encoding": "linear"}]})");
    REQUIRE(testing::runInProcess("render " + (sceneDir() / "make.json").string() + " --quiet").status == 0);
    for (const auto& fe : {std::pair<fs::path, std::string>{grey16, "sRGB"}, {grey8tif, "linear"}}) {
        const fs::path& file = fe.first;
        const std::string& encoding = fe.second, label = file.string();
        INFO(label);
        const std::string rel = fs::relative(file, sceneDir()).string();
        const std::string pbrt = kV4 + R"(Texture "t" "float" "imagemap" "string filename" ")" + rel +
                                 R"(" Material "conductor" "texture roughness" "t")";
        const std::string hand = R"("t": {"type": "image", "filter": "bilinear", "filename": ")" + file.string() +
                                 R"(", "encoding": ")" + encoding + R"("})";
        CHECK(maxDiff(bakeImported(pbrt), bakeHand(hand, "t")) == 0);
    }
}

TEST_CASE("import-pbrt: directionmix weighs tex1 by |n · dir| (the flat bake and the sphere)") {
    // Flat bake: n = (0, 0, 1) everywhere; dir = (0, 1, 1)/√2 gives w = 1/√2.
    const std::string mix = R"(Texture "t" "float" "directionmix" "float tex1" [1] "float tex2" [0.25]
                               "vector3 dir" [0 1 1] Material "conductor" "texture roughness" "t")";
    std::vector<float> flat = bakeImported(kV4 + mix);
    const double w = 1 / std::sqrt(2.0);
    for (float v : flat) CHECK(std::fabs(v - (w * 1 + (1 - w) * 0.25)) < 1e-6);

    // Rotate 90 about x takes the texture-space dir (0, 1, 0) to (0, 0, 1) (pbrt-v4 transforms dir out of
    // texture space), so on the flat bake w = 1 everywhere.
    std::vector<float> rotated =
        bakeImported(kV4 + R"(Rotate 90 1 0 0 Texture "t" "float" "directionmix" "float tex1" [1] "float tex2" [0]
                              Material "conductor" "texture roughness" "t")");
    for (float v : rotated) CHECK(std::fabs(v - 1) < 1e-6);

    // On the sphere bake grid n(u, v) = (sin θ cos φ, sin θ sin φ, cos θ), φ = 2πu, θ = π(1 − v), u and v the
    // pixel centres; tex1 = 1 and tex2 = 0 make the value w = |n · dir| itself.
    auto imp = importText(kV4 + R"(Texture "t" "float" "directionmix" "float tex1" [1] "float tex2" [0]
                                    "vector3 dir" [1 2 2] Material "conductor" "texture roughness" "t")");
    imp.graph["surface"] = {{"shape", "sphere"}};
    std::vector<float> sphere = testing::bakeFloat(imp.graph.dump());
    double worst = 0;
    for (int j = 0; j < kRes; ++j)
        for (int i = 0; i < kRes; ++i) {
            const double u = (i + 0.5) / kRes, v = 1 - (j + 0.5) / kRes;
            const double phi = 2 * M_PI * u, th = M_PI * (1 - v);
            const double n[3] = {std::sin(th) * std::cos(phi), std::sin(th) * std::sin(phi), std::cos(th)};
            const double expect = std::fabs(n[0] * 1 + n[1] * 2 + n[2] * 2) / 3;
            worst = std::max(worst, std::fabs(sphere[size_t(j * kRes + i)] - expect));
        }
    CHECK(worst < 1e-5);
}

TEST_CASE("import-pbrt: Include and Import relative to the including file, comments, and only what materials use") {
    const std::string main = R"(# the scene
        LookAt 0 0 5 0 0 0 0 1 0   # a camera: skipped
        Camera "perspective" "float fov" [45]
        WorldBegin
        Include "sub/textures.pbrt"
        LightSource "point" "rgb I" [1 1 1]
        MakeNamedMaterial "floor" "string type" "diffuse" "texture reflectance" [ "checks" ]
        NamedMaterial "floor"
        Shape "sphere")";
    auto imp = importText(main, {},
                          {{"sub/textures.pbrt", "Import \"more.pbrt\"  # next to this file\n"
                                                 "Texture \"unused\" \"float\" \"windy\"\n"},
                           {"sub/more.pbrt", "Texture \"checks\" \"spectrum\" \"checkerboard\"\n"
                                             "  \"float uscale\" [4] \"float vscale\" [4]  # 4x4\n"}});
    CHECK(imp.graph["nodes"].size() == 1);
    CHECK(imp.graph["nodes"].contains("checks"));
    REQUIRE(imp.graph["outputs"].size() == 1);
    CHECK(imp.graph["outputs"][0]["file"] == "floor.reflectance.png");
    REQUIRE(imp.unreferenced.size() == 1);
    CHECK(imp.unreferenced[0] == "unused");

    texbake::PbrtImportOptions all;
    all.all = true;
    auto every = importText(main, all);
    CHECK(every.graph["outputs"].size() == 2);
    CHECK(every.graph["outputs"][1]["file"] == "texture.unused.png");
}

TEST_CASE("import-pbrt: slots become files (colour sRGB 8-bit, float 16-bit linear, displacement a height EXR and a normal map)") {
    const std::string scene = kV4 + R"(
        Texture "albedo" "spectrum" "checkerboard"
        Texture "rough" "float" "fbm"
        Texture "bump" "float" "wrinkled"
        MakeNamedMaterial "stone" "string type" "coateddiffuse" "texture reflectance" "albedo"
            "texture roughness" "rough" "texture displacement" "bump"
        Material "diffuse" "texture reflectance" "albedo" "float roughness" 0.5
        Material "conductor" "rgb reflectance" [0.9 0.9 0.9]
        MakeNamedMaterial "old" "string type" "diffuse" "texture displacement" "rough")";
    auto imp = importText(scene);
    const auto& outs = imp.graph["outputs"];
    REQUIRE(outs.size() == 7);
    CHECK(outs[0] == nlohmann::ordered_json({{"node", "albedo"}, {"file", "stone.reflectance.png"}}));
    CHECK(outs[1] == nlohmann::ordered_json(
                         {{"node", "rough"}, {"file", "stone.roughness.png"}, {"dtype", "uint16"}, {"encoding", "linear"}}));
    CHECK(outs[2] == nlohmann::ordered_json({{"node", "bump"}, {"file", "stone.displacement.exr"}, {"dtype", "float"}}));
    CHECK(outs[3]["file"] == "stone.displacement.normal.png");
    CHECK(imp.graph["nodes"][outs[3]["node"].get<std::string>()] ==
          nlohmann::ordered_json({{"type", "normalmap"}, {"height", "bump"}}));
    CHECK(outs[4]["file"] == "material1.reflectance.png");  // anonymous materials are numbered in file order
    CHECK(outs[5]["file"] == "old.displacement.exr");
    CHECK(outs[6]["file"] == "old.displacement.normal.png");
    // pbrt-v3's height slot is "bumpmap": the same pair of files.
    const auto v3 = importText(R"(WorldBegin Texture "rough" "float" "fbm"
        MakeNamedMaterial "old" "string type" "matte" "texture bumpmap" "rough" WorldEnd)");
    REQUIRE(v3.graph["outputs"].size() == 2);
    CHECK(v3.graph["outputs"][0] == nlohmann::ordered_json({{"node", "rough"}, {"file", "old.bumpmap.exr"}, {"dtype", "float"}}));
    CHECK(v3.graph["outputs"][1]["file"] == "old.bumpmap.normal.png");
    // --material picks; an unknown name says the closest.
    texbake::PbrtImportOptions pick;
    pick.materials = {"old"};
    CHECK(importText(scene, pick).graph["outputs"].size() == 2);
    pick.materials = {"ston"};
    // The library names the run option by its own word; the command line by its flag.
    CHECK(importError(scene, pick) == "material ston: the scene has no material of that name; did you mean \"stone\"?");
    const auto r = testing::runInProcess("import-pbrt " + (sceneDir() / "scene.pbrt").string() + " --material ston -o " +
                                         (sceneDir() / "never.json").string());
    CHECK(r.status == 1);
    CHECK(r.err == "texbake: error: --material ston: the scene has no material of that name; did you mean \"stone\"?\n");
    CHECK_FALSE(fs::exists(sceneDir() / "never.json"));
}

TEST_CASE("import-pbrt: errors name file:line (and the column for syntax), the directive, and the closest name") {
    const std::string f = (sceneDir() / "scene.pbrt").string();
    struct Case {
        std::string pbrt, expect;
    };
    const std::vector<Case> cases = {
        {"WorldBegin\nTexture \"t\" \"float\n", f + ":2:13: syntax error: string not closed"},
        {"Textur \"t\" \"float\" \"fbm\"", f + ":1:1: syntax error: unknown directive \"Textur\"; did you mean \"Texture\"?"},
        {"Texture \"t\" \"float\" \"fbm\" \"integer octaves\" [1.2.3]", f + ":1:46: syntax error: \"1.2.3\" is not a finite number"},
        {"Texture \"t\" \"float\" \"fbm\" \"integer octaves\" [4", f + ":1:1: syntax error: the file ends where \"]\""},
        {"Texture \"t\"", f + ":1:1: syntax error: the file ends where the texture's type"},
        {"Texture \"t\" \"float\" \"fbm\" \"octaves\" [4]", f + ":1:27: syntax error: a parameter is declared as \"TYPE NAME\""},
        {"Texture \"t\" \"float\" \"fbm\" \"int octaves\" [4]", f + ":1:27: unknown parameter type \"int\""},
        {"\n\nTexture \"t\" \"float\" \"checkerbaord\"",
         f + ":3: Texture \"t\": unknown texture class \"checkerbaord\"; did you mean \"checkerboard\"?"},
        {"Texture \"t\" \"float\"\n \"checkerboard\" \"float uscal\" [2]",
         f + ":2: Texture \"t\": checkerboard has no parameter \"uscal\"; did you mean \"uscale\"?"},
        {"Texture \"t\" \"spectrum\" \"checkerboard\" \"float tex1\" [2]",
         f + ":1: Texture \"t\": \"float tex1\" has the wrong type or count: expected \"rgb tex1\" [r g b]"},
        {"Texture \"t\" \"float\" \"fbm\" \"float octaves\" [2]", f + ":1: Texture \"t\": \"float octaves\" has the wrong type"},
        {"Texture \"t\" \"float\" \"scale\" \"texture tex1\" \"later\"",
         f + ":1: Texture \"t\": texture \"later\" is not declared before its use"},
        {"Texture \"c\" \"spectrum\" \"constant\"\nTexture \"t\" \"float\" \"scale\" \"texture tex1\" \"c\"",
         f + ":2: Texture \"t\": \"tex1\" needs a float texture, and \"c\" is a spectrum texture"},
        {"Texture \"t\" \"spectrum\" \"constant\" \"spectrum value\" \"metal-Cu-eta\"",
         f + ":1: Texture \"t\": \"spectrum value\": only RGB spectra are supported"},
        {"Texture \"t\" \"spectrum\" \"constant\" \"blackbody value\" [5500]",
         f + ":1: Texture \"t\": \"blackbody value\": only RGB spectra are supported"},
        {"Texture \"t\" \"spectrum\" \"imagemap\" \"string filename\" \"nothere.png\"",
         f + ":1: Texture \"t\": image \"nothere.png\" not found"},
        {"Texture \"t\" \"spectrum\" \"imagemap\"", f + ":1: Texture \"t\": imagemap needs \"string filename\""},
        {"Texture \"t\" \"spectrum\" \"ptex\" \"string filename\" \"a.ptx\"", f + ":1: Texture \"t\": ptex is not supported"},
        {"Texture \"t\" \"float\" \"marble\"", f + ":1: Texture \"t\": pbrt's marble is a spectrum texture only"},
        {"Texture \"t\" \"colour\" \"fbm\"", f + ":1: Texture \"t\": type \"colour\" is neither"},
        {"Texture \"t\" \"float\" \"checkerboard\" \"string mapping\" \"spherial\"",
         f + ":1: Texture \"t\": unknown mapping \"spherial\"; did you mean \"spherical\"?"},
        {"Texture \"t\" \"float\" \"checkerboard\" \"integer dimension\" [4]", f + ":1: Texture \"t\": dimension must be 2 or 3"},
        {"Texture \"t\" \"float\" \"checkerboard\" \"string aamode\" \"box\"", f + ":1: Texture \"t\": aamode must be"},
        {"Material \"diffuse\" \"texture reflectance\" \"nope\"",
         f + ":1: material \"material1\": texture \"nope\" is not declared before its use"},
        {"Texture \"c\" \"spectrum\" \"constant\"\nMaterial \"diffuse\" \"texture displacement\" \"c\"",
         f + ":2: material \"material1\": \"displacement\" needs a float texture"},
        {"Include \"missing.pbrt\"", f + ":1: cannot open included file"},
        {"AttributeEnd", f + ":1: AttributeEnd without a matching begin"},
        {"CoordSysTransform \"camra\"", f + ":1: CoordSysTransform: no coordinate system named \"camra\""},
        {"Rotate 10 0 0 0", f + ":1: Rotate: the axis must not be the zero vector"},
        {"Texture \"t\" \"float\" \"fbm\"\nMaterial \"diffuse\" \"rgb reflectance\" [1 1 1]",
         f + ": no selected material uses a texture: nothing to bake (all bakes every texture)"},
        {"Shape \"sphere\"", f + ": the scene declares no material: nothing to bake"},
        {"MakeNamedMaterial \"caf\xe9\"", f + ":1:19: syntax error: the string is not valid UTF-8"},  // Latin-1 é
        {"WorldBegin Scale 0 1 1 Texture \"t\" \"float\" \"fbm\" Material \"conductor\" \"texture roughness\" \"t\"",
         f + ":1: Texture \"t\": its transform is singular"},
    };
    for (const Case& c : cases) {
        INFO(c.pbrt);
        const std::string got = importError(c.pbrt);
        INFO(got);
        CHECK(got.rfind(c.expect, 0) == 0);
    }
}

TEST_CASE("import-pbrt and render SCENE.pbrt from the command line: the same bits, and nothing written on an error") {
    const fs::path dir = testing::scratchDir("pbrt_cli");
    testing::writeFile(dir / "scene.pbrt", R"(WorldBegin
        Texture "c" "spectrum" "checkerboard" "float uscale" [4] "float vscale" [4]
        Texture "h" "float" "fbm"
        MakeNamedMaterial "m" "string type" "diffuse" "texture reflectance" "c" "texture displacement" "h")");
    const std::string s = (dir / "scene.pbrt").string();
    auto r = testing::runInProcess("import-pbrt " + s + " -o " + (dir / "g" / "graph.json").string() + " --res 32X16");
    REQUIRE(r.status == 0);
    // An upper-case X is WxH as everywhere else: 32 wide, 16 high (it once
    // passed the check and was read as 32 by the default 512).
    CHECK(nlohmann::json::parse(testing::slurp(dir / "g" / "graph.json"))["resolution"] == nlohmann::json({32, 16}));
    r = testing::runInProcess("import-pbrt " + s + " -o " + (dir / "g" / "graph.json").string() + " --res 32x16");
    REQUIRE(r.status == 0);
    r = testing::runInProcess("render " + (dir / "g" / "graph.json").string() + " --outdir " + (dir / "a").string());
    REQUIRE(r.status == 0);
    r = testing::runInProcess("render " + s + " --res 32x16 --outdir " + (dir / "b").string());
    REQUIRE(r.status == 0);
    for (const char* f : {"m.reflectance.png", "m.displacement.exr", "m.displacement.normal.png"}) {
        INFO(std::string(f));
        REQUIRE(fs::exists(dir / "a" / f));
        CHECK(maxDiff(pixels(dir / "a" / f), pixels(dir / "b" / f)) == 0);
    }
    // -o with a bare file name: the graph's image paths are relative to the
    // current folder, where it is written (run from a folder of its own).
    fs::create_directories(dir / "scene2" / "tex");
    fs::copy_file(testing::sourcePath("data/images/checker.png"), dir / "scene2" / "tex" / "c.png");
    testing::writeFile(dir / "scene2" / "s.pbrt", R"(Texture "i" "spectrum" "imagemap" "string filename" "tex/c.png"
        Material "diffuse" "texture reflectance" "i")");
    fs::create_directories(dir / "here");
    const fs::path cwd = fs::current_path();
    fs::current_path(dir / "here");
    r = testing::runInProcess("import-pbrt ../scene2/s.pbrt -o g.json --res 8x8");
    const auto graph = nlohmann::json::parse(testing::slurp(dir / "here" / "g.json"));
    const auto rendered = testing::runInProcess("render g.json --quiet");
    fs::current_path(cwd);
    REQUIRE(r.status == 0);
    CHECK(graph["nodes"]["i"]["filename"] == "../scene2/tex/c.png");
    CHECK(rendered.status == 0);
    CHECK(fs::exists(dir / "here" / "material1.reflectance.png"));
    // An error: one line naming the place, exit 1, no graph and no image.
    testing::writeFile(dir / "bad.pbrt", "WorldBegin\nTexture \"c\" \"spectrum\" \"checkerbord\"\n");
    const std::string b = (dir / "bad.pbrt").string();
    r = testing::runTexbake("import-pbrt " + b + " -o " + (dir / "bad.json").string());
    CHECK(r.status == 1);
    CHECK(r.err == "texbake: error: " + b + ":2: Texture \"c\": unknown texture class \"checkerbord\"; did you mean \"checkerboard\"?\n");
    CHECK(!fs::exists(dir / "bad.json"));
    r = testing::runTexbake("render " + b + " --outdir " + (dir / "c").string());
    CHECK(r.status == 1);
    CHECK(!fs::exists(dir / "c"));
}

TEST_CASE("import-pbrt: a parameter given twice in one directive takes the first, as pbrt does, with a note naming it") {
    // pbrt-v4's parameter lookup returns the first parameter of a name and
    // says nothing of the rest (mmp's villa has such a material): the graph
    // must be the one without the second, and its description says where.
    const std::string twice = kV4 + "Texture \"t\" \"float\" \"fbm\" \"integer octaves\" [4] \"integer octaves\" [5]\n"
                                    "Material \"diffuse\" \"texture reflectance\" \"t\" \"texture reflectance\" \"nope\"";
    const std::string once = kV4 + "Texture \"t\" \"float\" \"fbm\" \"integer octaves\" [4]\n"
                                   "Material \"diffuse\" \"texture reflectance\" \"t\"";
    const texbake::PbrtImport a = importText(twice), b = importText(once);
    std::string da = a.graph["description"].get<std::string>();
    INFO(da);
    // Columns counted by hand: the second declaration's opening quote.
    CHECK(da.find("scene.pbrt:2:49: parameter \"octaves\" is given twice; the first is used, as pbrt does") != std::string::npos);
    CHECK(da.find("scene.pbrt:3:46: parameter \"reflectance\" is given twice") != std::string::npos);
    nlohmann::ordered_json ga = a.graph, gb = b.graph;
    ga.erase("description");
    gb.erase("description");
    CHECK(ga == gb);
    CHECK(bakeImported(twice) == bakeImported(once));
}

TEST_CASE("import-pbrt --list: what would be baked, per material and slot, with the notes, and nothing written") {
    // Expected lines written out from the scene by hand: one per output file
    // the graph would name (a displacement makes a height and a normal map),
    // the unused texture with --all, the parameter-twice note, the 3D
    // texture's note (its map depends on the object's points).
    const fs::path dir = testing::scratchDir("pbrt_list");
    testing::writeFile(dir / "scene.pbrt", "WorldBegin\n"
                                           "Texture \"c\" \"spectrum\" \"checkerboard\"\n"
                                           "Texture \"h\" \"float\" \"fbm\" \"integer octaves\" [3] \"integer octaves\" [4]\n"
                                           "Texture \"spare\" \"float\" \"wrinkled\"\n"
                                           "MakeNamedMaterial \"m\" \"string type\" \"diffuse\" \"texture reflectance\" \"c\" "
                                           "\"texture displacement\" \"h\"\n");
    const std::string s = (dir / "scene.pbrt").string();
    auto r = testing::runInProcess("import-pbrt " + s + " --list");
    REQUIRE(r.status == 0);
    CHECK(r.out == "material\tslot\ttexture\tfile\n"
                   "m\treflectance\tc\tm.reflectance.png\n"
                   "m\tdisplacement\th\tm.displacement.exr\n"
                   "m\tdisplacement\th\tm.displacement.normal.png\n"
                   "note: " + s + ":3:49: parameter \"octaves\" is given twice; the first is used, as pbrt does\n"
                   "note: pbrt-v4 filters its 2D checkerboard with a tent over the footprint; the graph uses texbake's "
                   "closed form (the exact box over the pixel's parallelogram footprint)\n"
                   // fbm is a 3D texture: its map needs the object's points.
                   "note: 1 texture maps the object's points, not its (u, v): h (3D); baked over the flat square's "
                   "points (u, v, 0), one slice of each, where pbrt shades them over the object's geometry, which "
                   "texbake does not read (it does for one full sphere or cylinder)\n"
                   "note: 1 texture no material uses, not baked (--all bakes them): spare\n");
    r = testing::runInProcess("import-pbrt " + s + " --dry-run --all");
    REQUIRE(r.status == 0);
    CHECK(r.out.find("-\ttexture.spare\tspare\ttexture.spare.png\n") != std::string::npos);
    CHECK(r.out.find("not baked") == std::string::npos);
    r = testing::runInProcess("import-pbrt " + s + " --list -o " + (dir / "g.json").string());
    CHECK(r.status == 2);
    CHECK(!fs::exists(dir / "g.json"));
}

TEST_CASE("import-pbrt: a shape's alpha texture is a shape texture, not an unused one, baked with --all as SHAPE.alpha.png") {
    // The expected outputs written out from the scene: the second shape (a
    // sphere, the file's second Shape) cuts itself out with "leaf"; "spare"
    // is used by nothing.
    const std::string scene = kV4 +
        "Texture \"kd\" \"spectrum\" \"checkerboard\"\n"
        "Texture \"leaf\" \"float\" \"dots\"\n"
        "Texture \"spare\" \"float\" \"fbm\"\n"
        "Material \"diffuse\" \"texture reflectance\" \"kd\"\n"
        "Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0] \"integer indices\" [0 1 2]\n"
        "Shape \"sphere\" \"float radius\" 2 \"texture alpha\" \"leaf\"\n";
    const texbake::PbrtImport plain = importText(scene);
    CHECK(plain.unreferenced == std::vector<std::string>{"spare"});
    CHECK(plain.shapeTextures == std::vector<std::string>{"sphere2.alpha (leaf)"});
    texbake::PbrtImportOptions all;
    all.all = true;
    const texbake::PbrtImport a = importText(scene, all);
    std::vector<std::string> files;
    for (auto& o : a.graph["outputs"]) files.push_back(o["file"].get<std::string>());
    CHECK(files == std::vector<std::string>{"material1.reflectance.png", "sphere2.alpha.png", "texture.spare.png"});
    // The shape's alpha is the dots node, baked as a float map: the same bits as the texture alone.
    const std::string alone = kV4 + "Texture \"leaf\" \"float\" \"dots\"\nMaterial \"conductor\" \"texture roughness\" \"leaf\"\n";
    nlohmann::ordered_json g = a.graph;
    g["outputs"] = nlohmann::ordered_json::array({a.graph["outputs"][1]});
    CHECK(testing::bakeFloat(g.dump()) == bakeImported(alone));
    CHECK(importError(kV4 + "Texture \"leaf\" \"float\" \"dots\"\nShape \"sphere\" \"texture alpha\" \"lef\"")
              .find(":3: Shape \"sphere\": texture \"lef\" is not declared before its use; did you mean \"leaf\"?") != std::string::npos);
}

TEST_CASE("import-pbrt: a float imagemap of an RGB file is one value per texel, as pbrt-v4 and pbrt-v3 read it") {
    // Real scenes' bump maps are 16-bit RGB PNGs (zero-day). Before, such a
    // texture became an RGB node: a roughness written as a 3-channel file, a
    // displacement refused ("the height must be a float texture"). Expected
    // values written out from pbrt's rules, from the texels OpenImageIO reads:
    // pbrt decodes a PNG as sRGB by its extension (16-bit too, IEC 61966-2-1);
    // pbrt-v4's bilinear takes the mean of the decoded R, G, B
    // (MIPMap::Bilerp<Float>), its point lookup channel 0 (Texel<Float>);
    // pbrt-v3 the Y weights of RGBSpectrum::y() over the file's values, then
    // its inverse gamma.
    const fs::path img = sceneDir() / "textures" / "bump16.png";
    fs::create_directories(img.parent_path());
    std::vector<float> rgb(size_t(kRes) * kRes * 3);
    for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = float((i * 7919) % 65536) / 65535.0f;
    {
        auto out = OIIO::ImageOutput::create(img.string());
        REQUIRE(out);
        REQUIRE(out->open(img.string(), OIIO::ImageSpec(kRes, kRes, 3, OIIO::TypeDesc::UINT16)));
        REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, rgb.data()));
        out->close();
    }
    const std::vector<float> texels = pixels(img);  // as stored: the 16-bit codes / 65535
    auto srgb = [](double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); };
    struct Case {
        const char* what;
        std::string pbrt;
        std::function<double(const float*)> expected;
    };
    const std::string tex = R"(Texture "h" "float" "imagemap" "string filename" "textures/bump16.png" )";
    const std::vector<Case> cases = {
        {"pbrt-v4, bilinear (its default): the mean", kV4 + tex + "\nMaterial \"conductor\" \"texture roughness\" \"h\"",
         [&](const float* t) { return (srgb(t[0]) + srgb(t[1]) + srgb(t[2])) / 3; }},
        {"pbrt-v4, point: channel 0", kV4 + tex + "\"string filter\" \"point\"\nMaterial \"conductor\" \"texture roughness\" \"h\"",
         [&](const float* t) { return srgb(t[0]); }},
        {"pbrt-v3: the luminance, then decoded",
         "WorldBegin\n" + tex + "\"bool trilinear\" \"true\"\nMaterial \"metal\" \"texture roughness\" \"h\"\nWorldEnd",
         [&](const float* t) { return srgb(0.212671 * t[0] + 0.715160 * t[1] + 0.072169 * t[2]); }},
    };
    // Baked at 3x the image's size (pbrt's level rule then reads the finest
    // level), every third pixel at a texel's centre: there the bilinear
    // lookup is the texel itself.
    const int R = 3 * kRes;
    for (const Case& c : cases) {
        INFO(std::string(c.what));
        testing::writeFile(sceneDir() / "scene.pbrt", c.pbrt);
        texbake::PbrtImportOptions o;
        o.width = o.height = R;
        o.graphDir = fs::temp_directory_path();
        const auto imported = texbake::importPbrt(sceneDir() / "scene.pbrt", o);
        int channels = 0;
        const auto v = testing::bakeFloat(imported.graph.dump(), false, 64, 0, &channels);
        REQUIRE(channels == 1);
        REQUIRE(v.size() == size_t(R) * R);
        double worst = 0;
        for (int y = 0; y < kRes; ++y)
            for (int x = 0; x < kRes; ++x)
                worst = std::max(worst, std::fabs(v[size_t(3 * y + 1) * R + 3 * x + 1] -
                                                  c.expected(&texels[(size_t(y) * kRes + x) * 3])));
        CHECK(worst < 2e-6);
    }
    // The same file as a displacement: a height and its normal map bake.
    testing::writeFile(sceneDir() / "d.pbrt", kV4 + tex + "\nMaterial \"diffuse\" \"texture displacement\" \"h\"");
    const auto d = testing::runInProcess("render " + (sceneDir() / "d.pbrt").string() + " --res 24x24 --outdir " +
                                         (sceneDir() / "d").string());
    INFO(d.err);
    CHECK(d.status == 0);
    CHECK(fs::exists(sceneDir() / "d" / "material1.displacement.exr"));
    CHECK(fs::exists(sceneDir() / "d" / "material1.displacement.normal.png"));
}

TEST_CASE("import-pbrt: pbrt-v4's \"string normalmap\" is baked as MATERIAL.normalmap.png, linear; a missing file is an error") {
    // Real scenes give materials a normal map by file name (not a texture):
    // before, it was dropped, and a material with nothing else made nothing.
    // pbrt-v4 reads it linear, bilinear at its finest level, repeating; baked
    // at the image's own size every pixel is a texel, so the 8-bit codes
    // come back unchanged (linear in, linear out): the expected values are
    // the file's own bytes.
    const fs::path dir = testing::scratchDir("pbrt_normalmap");
    fs::create_directories(dir / "tex");
    const int W = 8, H = 4;
    std::vector<uint8_t> codes(size_t(W) * H * 3);
    for (size_t i = 0; i < codes.size(); ++i) codes[i] = uint8_t((i * 53 + 7) % 256);
    {
        auto out = OIIO::ImageOutput::create((dir / "tex" / "n.png").string());
        REQUIRE(out);
        REQUIRE(out->open((dir / "tex" / "n.png").string(), OIIO::ImageSpec(W, H, 3, OIIO::TypeDesc::UINT8)));
        REQUIRE(out->write_image(OIIO::TypeDesc::UINT8, codes.data()));
        out->close();
    }
    testing::writeFile(dir / "s.pbrt", "WorldBegin\nMakeNamedMaterial \"brick wall\" \"string type\" \"coateddiffuse\"\n"
                                       "    \"string normalmap\" \"tex/n.png\" \"float roughness\" [0.3]\n");
    auto r = testing::runInProcess("render " + (dir / "s.pbrt").string() + " --res 8x4 --outdir " + (dir / "o").string());
    INFO(r.err);
    REQUIRE(r.status == 0);
    const fs::path baked = dir / "o" / "brick_wall.normalmap.png";
    REQUIRE(fs::exists(baked));
    auto in = OIIO::ImageInput::open(baked.string());
    REQUIRE(in);
    REQUIRE(in->spec().nchannels == 3);
    std::vector<uint8_t> got(codes.size());
    REQUIRE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, got.data()));
    CHECK(got == codes);
    // --list names it.
    r = testing::runInProcess("import-pbrt " + (dir / "s.pbrt").string() + " --list");
    CHECK(r.out.find("brick wall\tnormalmap\ttex/n.png\tbrick_wall.normalmap.png") != std::string::npos);
    // A missing file: file:line of the parameter, nothing written.
    testing::writeFile(dir / "bad.pbrt", "WorldBegin\nMaterial \"diffuse\"\n  \"string normalmap\" \"tex/missing.png\"\n");
    r = testing::runInProcess("render " + (dir / "bad.pbrt").string() + " --outdir " + (dir / "bad").string());
    CHECK(r.status == 1);
    CHECK(r.err.find((dir / "bad.pbrt").string() + ":3:") != std::string::npos);
    CHECK(r.err.find("normal map \"tex/missing.png\" not found") != std::string::npos);
    CHECK(!fs::exists(dir / "bad"));
}

TEST_CASE("import-pbrt: material types and texture parameters are checked against pbrt-v4's and pbrt-v3's lists") {
    // Before, "texture reflectanc" wrote material1.reflectanc.png and
    // Material "difuse" was accepted; pbrt-v4 exits on both. The lists are
    // the texture names pbrt's material Create functions read (pbrt-v4's
    // materials.cpp, pbrt-v3's materials/*.cpp).
    const std::string f = (sceneDir() / "scene.pbrt").string();
    struct Case {
        std::string pbrt, expect;
    };
    const std::vector<Case> bad = {
        {kV4 + "Texture \"c\" \"spectrum\" \"constant\"\nMaterial \"diffuse\" \"texture reflectanc\" \"c\"",
         f + ":3: material \"material1\": pbrt-v4's \"diffuse\" material has no texture parameter \"reflectanc\"; did "
             "you mean \"reflectance\"?"},
        {kV4 + "Texture \"c\" \"spectrum\" \"constant\"\nMaterial \"difuse\" \"texture reflectance\" \"c\"",
         f + ":3: material \"material1\": unknown pbrt-v4 material type \"difuse\"; did you mean \"diffuse\"?"},
        {kV4 + "Texture \"c\" \"spectrum\" \"constant\"\nMakeNamedMaterial \"m\"\n  \"string type\" \"matte\" \"texture Kd\" \"c\"",
         f + ":4: material \"m\": unknown pbrt-v4 material type \"matte\" (a pbrt-v3 material; texbake reads a file as "
             "pbrt-v3 when it has WorldEnd)"},
        {"WorldBegin\nTexture \"c\" \"color\" \"constant\"\nMaterial \"plastic\" \"texture reflectance\" \"c\"\nWorldEnd",
         f + ":3: material \"material1\": pbrt-v3's \"plastic\" material has no texture parameter \"reflectance\" (its "
             "texture parameters: Kd Ks bumpmap roughness)"},
        {kV4 + "Texture \"c\" \"float\" \"constant\"\nMaterial \"interface\" \"texture displacement\" \"c\"",
         f + ":3: material \"material1\": pbrt-v4's \"interface\" material has no texture parameter \"displacement\" (it "
             "takes none)"},
    };
    for (const Case& c : bad) {
        INFO(c.pbrt);
        CHECK(importError(c.pbrt) == c.expect);
    }
    // Real scenes' combinations import: every v4 type with a texture slot it reads.
    const std::string good = kV4 + R"(Texture "f" "float" "fbm"
        Texture "s" "spectrum" "checkerboard"
        MakeNamedMaterial "cc" "string type" "coatedconductor" "texture interface.roughness" "f"
            "texture conductor.eta" "s" "texture conductor.k" "s" "texture displacement" "f"
        MakeNamedMaterial "cd" "string type" "coateddiffuse" "texture reflectance" "s" "texture albedo" "s" "texture g" "f"
        MakeNamedMaterial "co" "string type" "conductor" "texture reflectance" "s" "texture uroughness" "f"
        MakeNamedMaterial "de" "string type" "dielectric" "texture tint" "s" "texture vroughness" "f"
        MakeNamedMaterial "dt" "string type" "diffusetransmission" "texture transmittance" "s" "texture sigma" "f"
        MakeNamedMaterial "ha" "string type" "hair" "texture color" "s" "texture beta_m" "f"
        MakeNamedMaterial "ss" "string type" "subsurface" "texture mfp" "s" "texture reflectance" "s"
        MakeNamedMaterial "mx" "string type" "mix" "string materials" ["cc" "cd"] "texture amount" "f"
        MakeNamedMaterial "td" "string type" "thindielectric" "texture displacement" "f")";
    CHECK(importText(good).slots.size() == 21);  // 19 slots, two of them displacements (+ a normal map each)
    const std::string goodV3 = R"(WorldBegin Texture "f" "float" "fbm" Texture "s" "color" "checkerboard"
        MakeNamedMaterial "u" "string type" "uber" "texture Kd" "s" "texture opacity" "s" "texture index" "f"
        MakeNamedMaterial "d" "string type" "disney" "texture color" "s" "texture clearcoatgloss" "f"
        MakeNamedMaterial "t" "string type" "translucent" "texture reflect" "s" "texture transmit" "s"
        MakeNamedMaterial "k" "string type" "kdsubsurface" "texture mfp" "s" "texture bumpmap" "f" WorldEnd)";
    CHECK(importText(goodV3).slots.size() == 10);  // 9 slots, the bump map a height and a normal map
}

TEST_CASE("import-pbrt: textures whose map projects the object's points are named in a note, uv-mapped ones are not") {
    // Before, a planar, cylindrical or spherical map or a 3D texture was baked
    // over (u, v, 0) with no word (kroken's cups near-constant, book covers as
    // stripes). The note names each and says what the bake is.
    const auto imp = importText(kV4 + R"(Texture "flat" "spectrum" "checkerboard" "string mapping" "planar"
        Texture "ball" "spectrum" "checkerboard" "string mapping" "spherical"
        Texture "grain" "float" "wrinkled"
        Texture "plain" "spectrum" "checkerboard" "float uscale" [4]
        Material "diffuse" "texture reflectance" "flat"
        Material "diffuse" "texture reflectance" "ball"
        Material "conductor" "texture roughness" "grain" "texture reflectance" "plain")");
    std::string projected;
    for (const std::string& n : imp.notes)
        if (n.find("map the object's points") != std::string::npos) projected = n;
    CHECK(projected.rfind("3 textures map the object's points, not its (u, v): flat (planar), ball (spherical), grain (3D); "
                          "baked over the flat square's points (u, v, 0)", 0) == 0);
    CHECK(projected.find("plain") == std::string::npos);
}

TEST_CASE("import-pbrt: a material worn by one full sphere or cylinder bakes over that shape's (u, v), its points in world space") {
    // pbrt shades a 3D texture at the world-space point of the shape, which
    // is where the bake's (u, v) must take it. Expected values written out:
    // pbrt's sphere at (u, v) is p = r(sin θ cos φ, sin θ sin φ, cos θ), φ =
    // 2πu, θ = π(1 − v), its cylinder p = (r cos φ, r sin φ, zmin + v(zmax −
    // zmin)); the world point is the shape's transform of it (here Translate
    // then Rotate 90 about z then Scale 2: (x, y, z) → (t + R·2p)); the texture
    // reads the world point through its own space (identity here); the 3D
    // checkerboard is tex1 where ⌊x⌋ + ⌊y⌋ + ⌊z⌋ is even.
    const int N = kRes;
    auto checker = [](double x, double y, double z) {
        return (int(std::floor(x)) + int(std::floor(y)) + int(std::floor(z))) % 2 == 0 ? 1.0 : 0.0;
    };
    auto world = [](double x, double y, double z, double w[3]) {  // Translate 0.3 0.1 -0.2, Rotate 90 0 0 1, Scale 2 2 2
        w[0] = 0.3 - 2 * y, w[1] = 0.1 + 2 * x, w[2] = -0.2 + 2 * z;
    };
    for (const bool cylinder : {false, true}) {
        INFO((cylinder ? "cylinder" : "sphere"));
        const std::string shape = cylinder ? R"(Shape "cylinder" "float radius" [0.9] "float zmin" [-0.4] "float zmax" [1.1])"
                                           : R"(Shape "sphere" "float radius" [1.3])";
        const auto imp = importText(kV4 + R"(Texture "c" "float" "checkerboard" "integer dimension" [3]
            MakeNamedMaterial "m" "string type" "conductor" "texture roughness" "c"
            AttributeBegin
              Translate 0.3 0.1 -0.2 Rotate 90 0 0 1 Scale 2 2 2
              NamedMaterial "m"
              )" + shape + R"(
            AttributeEnd)");
        REQUIRE(imp.graph.contains("surface"));
        CHECK(imp.graph["surface"]["shape"] == (cylinder ? "cylinder" : "sphere"));
        const auto v = testing::bakeFloat(imp.graph.dump());
        REQUIRE(v.size() == size_t(N) * N);
        int wrong = 0;
        for (int y = 0; y < N; ++y)
            for (int x = 0; x < N; ++x) {
                const double u = (x + 0.5) / N, vv = 1 - (y + 0.5) / N, phi = 2 * M_PI * u;
                double p[3];
                if (cylinder) p[0] = 0.9 * std::cos(phi), p[1] = 0.9 * std::sin(phi), p[2] = -0.4 + vv * 1.5;
                else {
                    const double th = M_PI * (1 - vv);
                    p[0] = 1.3 * std::sin(th) * std::cos(phi), p[1] = 1.3 * std::sin(th) * std::sin(phi), p[2] = 1.3 * std::cos(th);
                }
                double w[3];
                world(p[0], p[1], p[2], w);
                wrong += std::abs(v[size_t(y) * N + x] - checker(w[0], w[1], w[2])) > 1e-6;
            }
        CHECK(wrong == 0);
    }
    // Two shapes wear it, or a mesh does: the flat square, and the note says so.
    const auto two = importText(kV4 + R"(Texture "c" "float" "checkerboard" "integer dimension" [3]
        MakeNamedMaterial "m" "string type" "conductor" "texture roughness" "c"
        NamedMaterial "m" Shape "sphere" Translate 3 0 0 Shape "sphere")");
    CHECK(!two.graph.contains("surface"));
    bool noted = false;
    for (const std::string& n : two.notes) noted |= n.find("c (3D); baked over the flat square") != std::string::npos;
    CHECK(noted);
}

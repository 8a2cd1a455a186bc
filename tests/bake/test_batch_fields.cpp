// What a bake reads of the sample batch: only the fields its nodes
// declare (a field poisoned with NaN that a node did not declare must not
// change a pixel).

#include <doctest/doctest.h>

#include <algorithm>
#include <cstring>
#include <iterator>
#include <limits>

#include "core/isa.h"
#include "helpers.h"
#include "mappings/mapping.h"
#include "texbake/probe.h"
#include "texbake/scene.h"
#include "core/program.h"
#include "geometry/camera.h"
#include "reference/camera_scalar.h"

using namespace texbake;

namespace {

/// Bakes the centre quarter of `cg` (every output as float), with the batch
/// fields its program does not read poisoned or not.
std::vector<std::vector<uint8_t>> bakeCentre(texbake::CompiledGraph& cg, bool poison, bool reference = false) {
    for (auto& o : cg.outputs) {
        o.dtype = texbake::DType::Float;
        o.srgb = false;
    }
    texbake::BakeOptions bo;
    bo.threads = 1;
    bo.reference = reference;
    bo.spp = 4;
    bo.x0 = cg.scene.width / 4;
    bo.x1 = cg.scene.width * 3 / 4;
    bo.y0 = cg.scene.height / 4;
    bo.y1 = cg.scene.height * 3 / 4;
    texbake::setPoisonUnreadFields(poison);
    std::vector<std::vector<uint8_t>> bytes;
    try {
        for (auto& im : texbake::bake(cg, bo)) bytes.push_back(im.bytes);
    } catch (...) {
        texbake::setPoisonUnreadFields(false);
        throw;
    }
    texbake::setPoisonUnreadFields(false);
    return bytes;
}

/// Reads b.u but says it reads nothing: what the check must catch.
class UndeclaredRead final : public texbake::TextureNode {
  public:
    explicit UndeclaredRead(unsigned says) : says_(says) {}
    unsigned reads() const override { return says_; }
    void eval(texbake::EvalContext&, const texbake::SampleBatch& b, texbake::Channels out) const override {
        for (size_t i = 0; i < b.n; ++i) out.c[0][i] = float(b.u[i]);
    }

  private:
    unsigned says_;
};

}  // namespace

TEST_CASE("every example and bench graph reads only the batch fields its nodes declare") {
    // The bake fills only the fields the program's nodes say they read
    // (TextureNode::reads); the others are left as they were. A node that
    // reads a field it did not declare would see stale values there. The
    // check: every graph of data/examples and data/bench baked (its centre
    // quarter, float) with the undeclared fields filled with NaN gives the
    // same bytes as the bake that skips them. A node that reads an
    // undeclared field gets NaN in the first and some other value in the
    // second — the control below shows the check catches it.
    size_t graphs = 0, narrowed = 0;
    for (const char* folder : {"data/examples", "data/bench"})
        for (const auto& entry : std::filesystem::directory_iterator(testing::sourcePath(folder))) {
            if (entry.path().extension() != ".json") continue;
            CAPTURE(entry.path().string());
            const texbake::Graph g =
                texbake::Graph::parse(testing::slurp(entry.path()), entry.path().string(), entry.path().parent_path());
            auto skip = texbake::compile(g), poisoned = texbake::compile(g);
            CHECK(bakeCentre(*skip, false) == bakeCentre(*poisoned, true));
            ++graphs;
            narrowed += skip->program->reads() != texbake::kAllFields;
        }
    MESSAGE(graphs << " graphs, " << narrowed << " of them read fewer than all fields");
    CHECK(graphs >= 30);
    CHECK(narrowed >= 10);

    // What a solid-mapped fbm reads: the point and its differentials only.
    auto fbm = texbake::compile(testing::graphFromText(
        R"({"version": 1, "resolution": [64, 48], "nodes": {"f": {"type": "fbm",
            "mapping": {"type": "mapping", "kind": "solid"}}}, "outputs": [{"node": "f", "file": "f.exr"}]})"));
    CHECK(fbm->program->reads() == (texbake::kFieldP | texbake::kFieldDpdxy));

    // Without the octave clamp (aamode none, and every --reference bake) a
    // noise node reads the point only: every sample has every octave. The
    // same check on such graphs — noise on the plane's grid, and through a
    // camera onto the sphere — and on the noise examples' reference bakes.
    for (const char* nodes :
         {R"("f": {"type": "fbm", "aamode": "none", "mapping": {"type": "mapping", "kind": "solid", "transform": [{"scale": 3}]}})",
          R"("f": {"type": "windy", "aamode": "none", "mapping": {"type": "mapping", "kind": "solid"}})",
          R"("f": {"type": "wrinkled", "aamode": "none", "octaves": 5, "mapping": {"type": "mapping", "kind": "solid", "transform": [{"rotate": {"angle": 30, "axis": [1, 1, 0]}}]}})"})
        for (const char* scene : {"", R"("surface": {"shape": "sphere"}, "camera": {"type": "perspective", "eye": [2.2, 0.4, 2.2], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov": 45},)"}) {
            const std::string text = std::string(R"({"version": 1, "resolution": [64, 48], )") + scene +
                                     R"("nodes": {)" + nodes + R"(}, "outputs": [{"node": "f", "file": "f.exr"}]})";
            CAPTURE(text);
            auto skip = texbake::compile(testing::graphFromText(text)), poisoned = texbake::compile(testing::graphFromText(text));
            CHECK(skip->program->reads() == texbake::kFieldP);
            CHECK(bakeCentre(*skip, false) == bakeCentre(*poisoned, true));
        }
    for (const char* example : {"fbm_seeds", "windy_plane", "wrinkled_swatch"}) {
        CAPTURE(example);
        const std::filesystem::path path = testing::sourcePath(std::string("data/examples/") + example + ".json");
        const texbake::Graph g = texbake::Graph::parse(testing::slurp(path), path.string(), path.parent_path());
        texbake::CompileOptions co;
        co.reference = true;
        auto skip = texbake::compile(g, co), poisoned = texbake::compile(g, co);
        CHECK(bakeCentre(*skip, false, true) == bakeCentre(*poisoned, true, true));
    }

    // The control: a node reading u while it declares nothing differs from
    // the same node declaring u (here under both the skipping bake and the
    // poisoned one), so a wrong declaration fails the check above.
    auto withNode = [&](unsigned says) {
        auto cg = texbake::compile(testing::graphFromText(
            R"({"version": 1, "resolution": [64, 48], "nodes": {"c": {"type": "constant", "value": 0.5}}, "outputs": [{"node": "c", "file": "f.exr"}]})"));
        cg->program = std::make_unique<texbake::Program>();
        cg->program->addRoot(cg->program->addStep(std::make_unique<UndeclaredRead>(says), "/nodes/u"));
        return cg;
    };
    auto honest = withNode(texbake::kFieldUV), lying = withNode(0);
    const auto want = bakeCentre(*honest, false);
    CHECK(bakeCentre(*honest, true) == want);
    CHECK(bakeCentre(*lying, true) != want);
    CHECK(bakeCentre(*lying, false) != want);
}

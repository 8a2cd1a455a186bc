// texbake import-pbrt: a pbrt scene's material textures as a texbake graph.

#include <cstdio>
#include <iostream>

#include "cli/cli.h"
#include "core/atomic_files.h"
#include "texbake/bake.h"
#include "texbake/error.h"
#include "core/limits.h"
#include "texbake/pbrt.h"

namespace texbake::cli {

namespace {

/// The notes of what --all would add: unused textures, shape textures.
std::vector<std::string> allNotes(const PbrtImport& imp) {
    std::vector<std::string> out;
    auto list = [](const std::vector<std::string>& v) {
        std::string s;
        for (auto& n : v) s += (s.empty() ? "" : ", ") + n;
        return s;
    };
    if (!imp.unreferenced.empty())
        out.push_back(std::to_string(imp.unreferenced.size()) + " texture" + (imp.unreferenced.size() == 1 ? "" : "s") +
                      " no material uses, not baked (--all bakes them): " + list(imp.unreferenced));
    if (!imp.shapeTextures.empty())
        out.push_back(std::to_string(imp.shapeTextures.size()) + " shape texture" +
                      (imp.shapeTextures.size() == 1 ? "" : "s") +
                      " (a shape's alpha), not baked (--all bakes them as SHAPE.alpha.png): " + list(imp.shapeTextures));
    return out;
}

}  // namespace

void addImportPbrt(CLI::App& app, int& status) {
    struct Args {
        std::string scene, output, res;
        std::vector<std::string> materials, limits;
        bool all = false, list = false;
        int version = 0;
    };
    auto a = std::make_shared<Args>();
    CLI::App* c = app.add_subcommand(
        "import-pbrt", "write a graph that bakes the textures a pbrt-v3/v4 scene's materials use");
    c->add_option("scene", a->scene, "the pbrt scene file (its Include/Import files are followed)")->required();
    c->add_option("-o,--output", a->output, "the graph file to write (default: standard output)");
    c->add_option("--material", a->materials, "only this material's texture slots (repeatable: one name per --material)")->allow_extra_args(false);
    c->add_flag("--all", a->all, "also bake the textures no material uses (texture.NAME.png)");
    c->add_option("--res", a->res, "the bake's resolution WxH (default 512x512)")->check(resolutionCheck());
    c->add_option("--pbrt-version", a->version, "3 or 4: whose semantics (default: 3 if the scene has WorldEnd, else 4)")
        ->check(CLI::IsMember({3, 4}));
    c->add_flag("--list,--dry-run", a->list,
                "print what would be baked, per material and slot, with the notes, instead of the graph (nothing written)")
        ->excludes(c->get_option("-o"));
    addLimitOption(c, a->limits);
    c->callback([a, &status] {
        PbrtImportOptions o;
        o.maxFileBytes = limitsFrom(a->limits).graphBytes;
        o.materials = a->materials;
        o.all = a->all;
        o.version = a->version;
        if (!a->res.empty()) std::tie(o.width, o.height) = sizeOf(a->res).pair();
        const std::filesystem::path out(a->output);
        // Image names relative to where the graph is read from: -o's folder
        // (the current one for a bare name, or for standard output).
        o.graphDir = a->output.empty() || out.parent_path().empty() ? std::filesystem::path(".") : out.parent_path();
        PbrtImport imp = importPbrt(a->scene, o);
        if (a->list) {
            // One line per output: material, slot, the pbrt texture, the file.
            std::printf("material\tslot\ttexture\tfile\n");
            for (const auto& s : imp.slots)
                std::printf("%s\t%s\t%s\t%s\n", s.material.empty() ? "-" : s.material.c_str(), s.slot.c_str(),
                            s.texture.c_str(), s.file.c_str());
            for (const auto& n : imp.notes) std::printf("note: %s\n", n.c_str());
            if (!a->all)
                for (const auto& n : allNotes(imp)) std::printf("note: %s\n", n.c_str());
            status = 0;
            return;
        }
        const std::string text = imp.graph.dump(2) + "\n";
        if (a->output.empty()) {
            std::cout << text;
        } else {
            writeFilesAtomic({out}, [&](size_t, const std::filesystem::path& temp) {
                std::FILE* f = std::fopen(temp.c_str(), "wb");
                if (!f || std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fclose(f) != 0)
                    throw Error(out.string(), "cannot write the graph");
            });
        }
        if (!a->all)
            for (const auto& n : allNotes(imp)) std::fprintf(stderr, "texbake: note: %s\n", n.c_str());
        status = 0;
    });
}

}  // namespace texbake::cli

#pragma once
// pbrt scenes as texbake graphs: the Texture and material directives of a
// pbrt-v3 or pbrt-v4 scene file become a graph with one output per material
// texture slot (texbake import-pbrt, texbake render SCENE.pbrt).

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "texbake/limits.h"

namespace texbake {

struct PbrtImportOptions {
    /// Only these materials' slots (empty: every material's); an unknown
    /// name is an error.
    std::vector<std::string> materials;
    /// Also bake every texture no material uses (as `texture.NAME.png`).
    bool all = false;
    /// The folder the graph will be read from: image file names are written
    /// relative to it (empty: the scene file's folder).
    std::filesystem::path graphDir;
    /// 3 or 4; 0 detects it (pbrt-v3 if any file has WorldEnd, else v4).
    int version = 0;
    int width = 512, height = 512;
    /// The largest scene file read (Limits::graphBytes, each included file too).
    long long maxFileBytes = Limits{}.graphBytes;
};

struct PbrtImport {
    nlohmann::ordered_json graph;
    /// What each output bakes, in the graph's order: the material and its
    /// slot ("texture.NAME" for an unused texture baked with `all`), the
    /// pbrt texture, and the file.
    struct Slot {
        std::string material, slot, texture, file;
    };
    std::vector<Slot> slots;
    std::vector<std::string> notes;  ///< what the graph's description notes, one each
    int version = 4;                      ///< the pbrt version whose semantics were used
    std::vector<std::string> unreferenced;  ///< textures declared but used by no (selected) material nor shape
    /// Shapes' textures ("texture alpha"), as "SHAPE.alpha (TEXTURE)"
    /// (SHAPE: the shape's type and its number in the file, "sphere3"):
    /// baked with `all` as SHAPE.alpha.png.
    std::vector<std::string> shapeTextures;
};

/// Reads `scene` and its Include/Import files. Syntax errors name
/// file:line:column; directive errors name the directive's file:line.
PbrtImport importPbrt(const std::filesystem::path& scene, const PbrtImportOptions& options = {});
/// The same for a scene's text; `name` labels messages, and its folder is
/// where Include files and images are looked for.
PbrtImport importPbrtText(const std::string& text, const std::filesystem::path& name,
                          const PbrtImportOptions& options = {});

}  // namespace texbake

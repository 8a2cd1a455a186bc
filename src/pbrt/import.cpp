// pbrt-v3/v4 scene files to texbake graphs, in two phases: reading
// (pbrt/reader.h: the token stream of the scene format, Include/Import
// followed, the transform tracked, the Texture, material and Shape
// directives kept and checked, everything else skipped) and conversion
// (pbrt/convert.h: what needs the whole file — the version, the materials,
// the surface — then each texture a chosen material reaches).

#include "texbake/pbrt.h"

#include "pbrt/convert.h"
#include "pbrt/reader.h"

namespace texbake {

PbrtImport importPbrt(const std::filesystem::path& scene, const PbrtImportOptions& options) {
    pbrt::SceneReader reader(scene.parent_path(), options.maxFileBytes);
    reader.readFile(scene, 0, nullptr);
    return pbrt::Converter(reader.take(), options, scene.parent_path()).convert(scene);
}

PbrtImport importPbrtText(const std::string& text, const std::filesystem::path& name,
                          const PbrtImportOptions& options) {
    pbrt::SceneReader reader(name.parent_path(), options.maxFileBytes);
    reader.readText(text, name, 0);
    return pbrt::Converter(reader.take(), options, name.parent_path()).convert(name);
}

}  // namespace texbake

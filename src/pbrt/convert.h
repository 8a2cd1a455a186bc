#pragma once
// The conversion phase of import-pbrt: a SceneFile (pbrt/reader.h) as a
// texbake graph. It decides what needs the whole file — the pbrt version
// (pbrt-v3 where a file has WorldEnd), each material's type and slots
// against that version's lists, which materials are baked, the surface
// (the flat square, or the one analytic shape the chosen materials are
// worn by) — then converts each texture a chosen slot reaches, once, by
// its class's row of the converter table (convert.cpp), and lays out the
// outputs.

#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pbrt/classes.h"
#include "pbrt/scene.h"
#include "texbake/pbrt.h"

namespace texbake::pbrt {

using json = nlohmann::ordered_json;

class Converter {
  public:
    /// `sceneDir`: the main file's folder (images are looked for there).
    Converter(SceneFile scene, const PbrtImportOptions& o, fs::path sceneDir);
    /// The graph for `scene` (the main file: named in messages and the
    /// graph's description).
    PbrtImport convert(const fs::path& scene);

    /// A class's converter: the node for texture `t` (inputs converted
    /// into `nodes` first).
    using ClassConverter = json (Converter::*)(const TextureDecl& t, json& nodes);

  private:
    static const std::map<std::string, ClassConverter>& converters();

    void checkMaterials() const;
    std::vector<const MaterialDecl*> chooseMaterials() const;
    /// The analytic shape the chosen materials are all worn by (sets
    /// objectToWorld_), or null for the flat square; `note` says which.
    json chooseSurface(const std::vector<const MaterialDecl*>& chosen, std::string& note);
    void outputs(const std::vector<const MaterialDecl*>& chosen, PbrtImport& out, json& nodes, json& outs);
    std::string describe(const fs::path& scene) const;

    std::string nodeFor(size_t index, json& nodes);
    json value(const TextureDecl& t, const std::string& name, PK kind, const json& def, json& nodes);
    json tex(const TextureDecl& t, const char* name, const json& def, json& nodes) {
        return value(t, name, PK::T, def, nodes);
    }
    json num(const TextureDecl& t, const char* name, double def, json& nodes) {
        return value(t, name, PK::Float, def, nodes);
    }
    json mapping2D(const TextureDecl& t);
    json mapping3D(const TextureDecl& t);

    // The converter table's rows.
    json constantNode(const TextureDecl& t, json& nodes);
    json scaleNode(const TextureDecl& t, json& nodes);
    json mixNode(const TextureDecl& t, json& nodes);
    json directionmixNode(const TextureDecl& t, json& nodes);
    json bilerpNode(const TextureDecl& t, json& nodes);
    json checkerboardNode(const TextureDecl& t, json& nodes);
    json dotsNode(const TextureDecl& t, json& nodes);
    json noiseNode(const TextureDecl& t, json& nodes);
    json windyNode(const TextureDecl& t, json& nodes);
    json marbleNode(const TextureDecl& t, json& nodes);
    json uvNode(const TextureDecl& t, json& nodes);
    json imagemapNode(const TextureDecl& t, json& nodes);

    std::string uniqueNode(const std::string& base);
    /// An image's path as the graph names it: relative to the folder the
    /// graph is read from (the scene's, unless told another), else absolute.
    fs::path forGraph(const fs::path& img) const;
    void note(const std::string& n);

    SceneFile scene_;
    const PbrtImportOptions& opt_;
    fs::path sceneDir_;
    int version_ = 4;
    std::vector<std::string> nodeOf_;  ///< each texture's node once converted
    int nesting_ = 0;
    Transform objectToWorld_ = Transform{};  ///< the analytic shape's, when the graph bakes over it
    std::set<std::string> usedNodes_;
    std::set<std::string> noteSeen_;
    std::vector<std::string> projected_;  ///< textures whose map depends on the object's points, as "NAME (KIND)"
};

}  // namespace texbake::pbrt

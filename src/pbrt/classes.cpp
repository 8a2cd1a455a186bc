#include "pbrt/classes.h"

namespace texbake::pbrt {

const std::set<std::string>& paramTypes() {
    static const std::set<std::string> types = {"float",  "integer", "bool",   "string",  "texture", "rgb",
                                           "color",  "spectrum", "blackbody", "point", "point2", "point3",
                                           "vector", "vector2", "vector3", "normal", "normal3"};
    return types;
}

const std::map<std::string, ClassSpec>& classes() {
    static const std::map<std::string, ClassSpec> c = {
        {"constant", {{{"value", PK::T}}}},
        {"scale", {{{"tex1", PK::T}, {"tex2", PK::T}, {"tex", PK::T}, {"scale", PK::FloatTex}}}},
        {"mix", {{{"tex1", PK::T}, {"tex2", PK::T}, {"amount", PK::FloatTex}}}},
        {"directionmix", {{{"tex1", PK::T}, {"tex2", PK::T}, {"dir", PK::Vector}}}},
        {"bilerp", {{{"v00", PK::T}, {"v01", PK::T}, {"v10", PK::T}, {"v11", PK::T}}, true}},
        {"checkerboard",
         {{{"tex1", PK::T}, {"tex2", PK::T}, {"dimension", PK::Int}, {"aamode", PK::String}}, true}},
        {"dots", {{{"inside", PK::T}, {"outside", PK::T}}, true}},
        {"fbm", {{{"octaves", PK::Int}, {"roughness", PK::Float}}}},
        {"wrinkled", {{{"octaves", PK::Int}, {"roughness", PK::Float}}}},
        {"windy", {{}}},
        {"marble",
         {{{"octaves", PK::Int}, {"roughness", PK::Float}, {"scale", PK::Float}, {"variation", PK::Float}},
          false,
          2}},
        {"imagemap",
         {{{"filename", PK::String},
           {"filter", PK::String},
           {"maxanisotropy", PK::Float},
           {"wrap", PK::String},
           {"scale", PK::Float},
           {"invert", PK::Bool},
           {"encoding", PK::String},
           {"gamma", PK::Bool},
           {"trilinear", PK::Bool}},
          true}},
        {"uv", {{}, true, 2}},
        {"ptex", {{}}},
    };
    return c;
}

const std::vector<std::pair<std::string, PK>>& mapping2DParams() {
    static const std::vector<std::pair<std::string, PK>> params = {{"mapping", PK::String}, {"uscale", PK::Float},
                                                            {"vscale", PK::Float},   {"udelta", PK::Float},
                                                            {"vdelta", PK::Float},   {"v1", PK::Vector},
                                                            {"v2", PK::Vector}};
    return params;
}

/// Each material type's texture parameters, as pbrt reads them (pbrt-v4's
/// src/pbrt/materials.cpp, pbrt-v3's src/materials/*.cpp: the names their
/// Create functions look up as textures). pbrt-v4 exits on an unknown type
/// and on any parameter its material does not read; pbrt-v3 warns and uses
/// matte — texbake refuses both, as a baked file named after a slot pbrt
/// never reads helps nobody.
const std::map<std::string, std::set<std::string>>& materialSlots(int version) {
    static const std::map<std::string, std::set<std::string>> v4 = [] {
        std::map<std::string, std::set<std::string>> m = {
            {"diffuse", {"reflectance", "sigma"}},
            {"coateddiffuse", {"reflectance", "uroughness", "vroughness", "roughness", "thickness", "g", "albedo"}},
            {"coatedconductor",
             {"interface.uroughness", "interface.vroughness", "interface.roughness", "thickness", "conductor.uroughness",
              "conductor.vroughness", "conductor.roughness", "conductor.eta", "conductor.k", "reflectance", "g",
              "albedo"}},
            {"conductor", {"eta", "k", "reflectance", "uroughness", "vroughness", "roughness"}},
            {"dielectric", {"uroughness", "vroughness", "roughness", "tint"}},
            {"thindielectric", {}},
            {"diffusetransmission", {"reflectance", "transmittance", "sigma"}},
            {"measured", {}},
            {"subsurface", {"sigma_a", "sigma_s", "reflectance", "mfp", "uroughness", "vroughness", "roughness"}},
        };
        for (auto& [type, slots] : m) slots.insert("displacement");
        m["hair"] = {"sigma_a", "color", "eumelanin", "pheomelanin", "eta", "beta_m", "beta_n", "alpha"};
        m["mix"] = {"amount"};
        m["interface"] = {};
        m["none"] = {};
        m[""] = {};
        return m;
    }();
    static const std::map<std::string, std::set<std::string>> v3 = [] {
        std::map<std::string, std::set<std::string>> m = {
            {"matte", {"Kd", "sigma"}},
            {"plastic", {"Kd", "Ks", "roughness"}},
            {"metal", {"eta", "k", "roughness", "uroughness", "vroughness"}},
            {"mirror", {"Kr"}},
            {"glass", {"Kr", "Kt", "index", "eta", "uroughness", "vroughness"}},
            {"translucent", {"Kd", "Ks", "reflect", "transmit", "roughness"}},
            {"uber", {"Kd", "Ks", "Kr", "Kt", "roughness", "uroughness", "vroughness", "index", "eta", "opacity"}},
            {"substrate", {"Kd", "Ks", "uroughness", "vroughness"}},
            {"subsurface", {"sigma_a", "sigma_s", "Kr", "Kt", "uroughness", "vroughness"}},
            {"kdsubsurface", {"Kd", "mfp", "Kr", "Kt", "uroughness", "vroughness"}},
            {"disney",
             {"color", "metallic", "eta", "roughness", "speculartint", "anisotropic", "sheen", "sheentint", "clearcoat",
              "clearcoatgloss", "spectrans", "scatterdistance", "flatness", "difftrans"}},
            {"fourier", {}},
        };
        for (auto& [type, slots] : m) slots.insert("bumpmap");
        m["hair"] = {"sigma_a", "color", "eumelanin", "pheomelanin", "eta", "beta_m", "beta_n", "alpha"};
        m["mix"] = {"amount"};
        m["none"] = {};
        m[""] = {};
        return m;
    }();
    return version >= 4 ? v4 : v3;
}

}  // namespace texbake::pbrt

// texbake schema: a JSON Schema (draft-07) of the graph format, generated
// from the node registry, for editors to validate graphs as they are typed.

#include <iostream>

#include "cli/cli.h"
#include "io/formats.h"
#include "texbake/registry.h"

namespace texbake {

using nlohmann::ordered_json;

namespace {

ordered_json ref(const std::string& name) { return {{"$ref", "#/definitions/" + name}}; }

ordered_json paramSchema(const ParamSpec& p) {
    ordered_json s;
    switch (p.kind) {
        case ParamKind::Float: s = {{"type", "number"}}; break;
        case ParamKind::Int: s = {{"type", "integer"}}; break;
        case ParamKind::Bool: s = {{"type", "boolean"}}; break;
        case ParamKind::Enum: s = {{"enum", p.choices}}; break;
        case ParamKind::String: s = {{"type", "string"}}; break;
        case ParamKind::Vec3:
            s = p.pairAllowed ? ordered_json{{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 2}, {"maxItems", 3}}
                              : ref("vec3");
            break;
        case ParamKind::Transform: s = ref("transform"); break;
        case ParamKind::Value: s = ref("value"); break;
        case ParamKind::Texture:
        case ParamKind::FloatTexture: s = ref("texture"); break;
        case ParamKind::Mapping: s = ref("mappingref"); break;
        case ParamKind::Range: s = {{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 2}, {"maxItems", 2}}; break;
        case ParamKind::Stops:
            s = {{"type", "array"},
                 {"minItems", 1},
                 {"items", {{"type", "array"}, {"minItems", 2}, {"maxItems", 2},
                            {"items", ordered_json::array({{{"type", "number"}}, ref("value")})}}}};
            break;
    }
    if ((p.kind == ParamKind::Float || p.kind == ParamKind::Int) && std::isfinite(p.lo)) s["minimum"] = p.lo;
    if ((p.kind == ParamKind::Float || p.kind == ParamKind::Int) && std::isfinite(p.hi)) s["maximum"] = p.hi;
    if (s.contains("$ref")) s = {{"allOf", ordered_json::array({s})}};  // draft-07 ignores siblings of $ref
    s["description"] = p.doc;
    if (!p.def.is_null()) s["default"] = p.def;
    return s;
}

ordered_json typeSchema(const NodeType& t) {
    ordered_json props = ordered_json::object();
    ordered_json required = {"type"};
    if (t.isMapping) {
        props["type"] = {{"const", "mapping"}};
        props["kind"] = {{"const", t.name}};
        required.push_back("kind");
    } else {
        props["type"] = {{"const", t.name}};
    }
    ordered_json oneOf = ordered_json::array();
    for (auto& p : t.params) {
        props[p.name] = paramSchema(p);
        if (p.required && p.alternative.empty()) required.push_back(p.name);
        if (p.required && !p.alternative.empty())  // exactly one of the two
            oneOf = {{{"required", {p.name}}}, {{"required", {p.alternative}}}};
    }
    ordered_json s = {{"type", "object"}, {"description", t.doc}, {"properties", props}, {"required", required},
                      {"additionalProperties", false}};
    if (!oneOf.empty()) s["oneOf"] = oneOf;
    return s;
}

}  // namespace

nlohmann::ordered_json graphSchema(const Registry& r) {
    ordered_json number = {{"type", "number"}};
    ordered_json vec3 = {{"type", "array"}, {"items", number}, {"minItems", 3}, {"maxItems", 3}};
    ordered_json nodes = ordered_json::array(), mappings = ordered_json::array();
    for (auto& t : r.textures()) nodes.push_back(typeSchema(t));
    for (auto& t : r.mappings()) mappings.push_back(typeSchema(t));
    nodes.push_back(ref("mapping"));
    ordered_json defs = {
        {"vec3", vec3},
        {"value", {{"oneOf", {number, vec3}}}},
        {"texture", {{"anyOf", {number, vec3, {{"type", "string"}, {"description", "a node name"}}, ref("node")}}}},
        {"mappingref", {{"anyOf", {{{"type", "string"}, {"description", "a mapping node's name"}}, ref("mapping")}}}},
        {"transform",
         {{"type", "array"},
          {"items",
           {{"type", "object"}, {"minProperties", 1}, {"maxProperties", 1}, {"additionalProperties", false},
            {"properties",
             {{"translate", vec3},
              {"scale", {{"oneOf", {number, vec3}}}},
              {"rotate",
               {{"type", "object"}, {"required", {"angle", "axis"}}, {"additionalProperties", false},
                {"properties", {{"angle", number}, {"axis", vec3}}}}},
              {"matrix", {{"type", "array"}, {"items", number}, {"minItems", 16}, {"maxItems", 16}}}}}}}}},
        {"node", {{"oneOf", nodes}}},
        {"mapping", {{"oneOf", mappings}}},
    };
    ordered_json source = {{"type", "string"}, {"description", "a node name, or NODE.r / NODE.g / NODE.b"}};
    ordered_json output = {
        {"type", "object"},
        {"required", {"file"}},
        {"oneOf", {{{"required", {"node"}}}, {{"required", {"channels"}}}, {{"required", {"layers"}}}}},
        {"additionalProperties", false},
        {"properties",
         {{"node", {{"type", "string"}}},
          {"channels",
           {{"type", "array"},
            {"minItems", 1},
            {"maxItems", 4},
            {"description", "packed channels, R, G, B, A by position (EXR: any names)"},
            {"items",
             {{"oneOf",
               {source,
                {{"type", "object"},
                 {"required", {"node"}},
                 {"additionalProperties", false},
                 {"properties", {{"node", source}, {"name", {{"type", "string"}}}}}}}}}}}},
          {"layers",
           {{"type", "object"},
            {"minProperties", 1},
            {"description", "OpenEXR layers: LAYER.Y or LAYER.R/G/B"},
            {"additionalProperties",
             {{"oneOf",
               {source,
                {{"type", "object"},
                 {"required", {"node"}},
                 {"additionalProperties", false},
                 {"properties", {{"node", source}, {"dtype", {{"enum", {"half", "float"}}}}}}}}}}}}},
          {"file", {{"type", "string"}, {"description", io::extensionList()}}},
          {"encoding", {{"enum", {"sRGB", "linear"}}}},
          {"dtype", {{"enum", io::dtypeNames()}}},
          {"compression",
           {{"type", "integer"}, {"minimum", 0}, {"maximum", 9}, {"description", "PNG only: zlib level (default 3)"}}},
          {"mipmap", {{"type", "boolean"}, {"description", ".exr and .tif: tiled, MIP-mapped (.tx always is)"}}},
          {"wrap", {{"enum", {"periodic", "clamp", "black", "mirror"}}}}}}};
    ordered_json surface = {
        {"type", "object"},
        {"additionalProperties", false},
        {"properties",
         {{"shape", {{"enum", {"plane", "sphere", "cylinder"}}}},
          {"radius", {{"type", "number"}, {"exclusiveMinimum", 0}}},
          {"zmin", number},
          {"zmax", number},
          {"outline", {{"enum", {"smooth", "hard"}}}}}}};
    ordered_json camera = {
        {"type", "object"},
        {"required", {"type"}},
        {"additionalProperties", false},
        {"properties",
         {{"type", {{"const", "perspective"}}},
          {"eye", vec3},
          {"look_at", vec3},
          {"up", vec3},
          {"fov", {{"type", "number"}, {"exclusiveMinimum", 0}, {"exclusiveMaximum", 180}}}}}};
    return {{"$schema", "http://json-schema.org/draft-07/schema#"},
            {"title", "texbake graph, version 1"},
            {"type", "object"},
            {"required", {"version"}},
            {"additionalProperties", false},
            {"properties",
             {{"version", {{"const", 1}}},
              {"description", {{"type", "string"}}},
              {"resolution",
               {{"type", "array"}, {"items", {{"type", "integer"}, {"minimum", 1}}}, {"minItems", 2}, {"maxItems", 2}}},
              {"surface", surface},
              {"camera", {{"oneOf", {{{"type", "null"}}, camera}}}},
              {"background", ref("value")},
              {"nodes", {{"type", "object"}, {"additionalProperties", ref("node")}}},
              {"outputs", {{"type", "array"}, {"items", output}}}}},
            {"definitions", defs}};
}

namespace cli {

void addSchema(CLI::App& app, int& status) {
    CLI::App* c = app.add_subcommand("schema", "print a JSON Schema of the graph format, generated from the registry");
    c->callback([&status] {
        std::cout << graphSchema(builtinRegistry()).dump(2) << "\n";
        status = 0;
    });
}

}  // namespace cli
}  // namespace texbake

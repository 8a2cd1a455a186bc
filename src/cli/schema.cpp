// texbake schema: a JSON Schema (draft-07) of the graph format, generated
// from the node registry, for editors to validate graphs as they are typed.

#include <iostream>
#include <map>
#include <stdexcept>

#include "cli/cli.h"
#include "graph/format.h"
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

/// {"type": "object", "properties": ...} over KEYS, the format's list of an
/// object's keys (graph/format.h), each key's schema from SCHEMAS: a key of
/// the list without one is a bug here, found by texbake schema's first run.
ordered_json objectOf(const format::Words& keys, const std::map<std::string, ordered_json>& schemas,
                      const format::Words& required = {}, const ordered_json& oneOf = nullptr) {
    ordered_json props = ordered_json::object();
    for (const std::string& k : keys) {
        auto it = schemas.find(k);
        if (it == schemas.end()) throw std::logic_error("texbake schema: no schema for the key \"" + k + "\"");
        props[k] = it->second;
    }
    ordered_json s = {{"type", "object"}};
    if (!required.empty()) s["required"] = required;
    if (!oneOf.is_null()) s["oneOf"] = oneOf;
    s["additionalProperties"] = false;
    s["properties"] = props;
    return s;
}

const ordered_json kNumber = {{"type", "number"}};
const ordered_json kVec3 = {{"type", "array"}, {"items", kNumber}, {"minItems", 3}, {"maxItems", 3}};

ordered_json definitions(const Registry& r) {
    ordered_json nodes = ordered_json::array(), mappings = ordered_json::array();
    for (auto& t : r.textures()) nodes.push_back(typeSchema(t));
    for (auto& t : r.mappings()) mappings.push_back(typeSchema(t));
    nodes.push_back(ref("mapping"));
    return {
        {"vec3", kVec3},
        {"value", {{"oneOf", {kNumber, kVec3}}}},
        {"texture", {{"anyOf", {kNumber, kVec3, {{"type", "string"}, {"description", "a node name"}}, ref("node")}}}},
        {"mappingref", {{"anyOf", {{{"type", "string"}, {"description", "a mapping node's name"}}, ref("mapping")}}}},
        {"transform",
         {{"type", "array"},
          {"items",
           {{"type", "object"}, {"minProperties", 1}, {"maxProperties", 1}, {"additionalProperties", false},
            {"properties",
             {{"translate", kVec3},
              {"scale", {{"oneOf", {kNumber, kVec3}}}},
              {"rotate",
               {{"type", "object"}, {"required", {"angle", "axis"}}, {"additionalProperties", false},
                {"properties", {{"angle", kNumber}, {"axis", kVec3}}}}},
              {"matrix", {{"type", "array"}, {"items", kNumber}, {"minItems", 16}, {"maxItems", 16}}}}}}}}},
        {"node", {{"oneOf", nodes}}},
        {"mapping", {{"oneOf", mappings}}},
    };
}

ordered_json outputSchema() {
    const ordered_json source = {{"type", "string"}, {"description", "a node name, or NODE.r / NODE.g / NODE.b"}};
    const ordered_json channel = objectOf(format::kChannelKeys, {{"node", source}, {"name", {{"type", "string"}}}}, {"node"});
    ordered_json layerDTypes = ordered_json::array();
    for (DType d : io::formatForPath("a.exr")->dtypes) layerDTypes.push_back(io::dtypeName(d));
    const ordered_json layer = objectOf(format::kLayerKeys, {{"node", source}, {"dtype", {{"enum", layerDTypes}}}}, {"node"});
    return objectOf(
        format::kOutputKeys,
        {{"node", {{"type", "string"}}},
         {"channels",
          {{"type", "array"},
           {"minItems", 1},
           {"maxItems", 4},
           {"description", "packed channels, R, G, B, A by position (EXR: any names)"},
           {"items", {{"oneOf", {source, channel}}}}}},
         {"layers",
          {{"type", "object"},
           {"minProperties", 1},
           {"description", "OpenEXR layers: LAYER.Y or LAYER.R/G/B"},
           {"additionalProperties", {{"oneOf", {source, layer}}}}}},
         {"file", {{"type", "string"}, {"description", io::extensionList()}}},
         {"encoding", {{"enum", format::kEncodings}}},
         {"dtype", {{"enum", io::dtypeNames()}}},
         {"compression",
          {{"type", "integer"}, {"minimum", 0}, {"maximum", 9}, {"description", "PNG only: zlib level (default 3)"}}},
         {"mipmap", {{"type", "boolean"}, {"description", ".exr and .tif: tiled, MIP-mapped (.tx always is)"}}},
         {"wrap", {{"enum", format::kWraps}}}},
        {"file"}, {{{"required", {"node"}}}, {{"required", {"channels"}}}, {{"required", {"layers"}}}});
}

ordered_json surfaceSchema() {
    return objectOf(format::surfaceKeys(), {{"shape", {{"enum", format::shapeNames()}}},
                                            {"radius", {{"type", "number"}, {"exclusiveMinimum", 0}}},
                                            {"zmin", kNumber},
                                            {"zmax", kNumber},
                                            {"outline", {{"enum", format::kOutlines}}}});
}

ordered_json cameraSchema() {
    // One camera type: its schema a "const", as before there were choices.
    const ordered_json type = format::kCameraTypes.size() == 1 ? ordered_json{{"const", format::kCameraTypes[0]}}
                                                                : ordered_json{{"enum", format::kCameraTypes}};
    return objectOf(format::kCameraKeys, {{"type", type},
                                       {"eye", kVec3},
                                       {"look_at", kVec3},
                                       {"up", kVec3},
                                       {"fov", {{"type", "number"}, {"exclusiveMinimum", 0}, {"exclusiveMaximum", 180}}}},
                    {"type"});
}

}  // namespace

nlohmann::ordered_json graphSchema(const Registry& r) {
    const ordered_json top = objectOf(
        format::kTopLevelKeys,
        {{"version", {{"const", 1}}},
         {"description", {{"type", "string"}}},
         {"resolution", {{"type", "array"}, {"items", {{"type", "integer"}, {"minimum", 1}}}, {"minItems", 2}, {"maxItems", 2}}},
         {"surface", surfaceSchema()},
         {"camera", {{"oneOf", {{{"type", "null"}}, cameraSchema()}}}},
         {"background", ref("value")},
         {"nodes", {{"type", "object"}, {"additionalProperties", ref("node")}}},
         {"outputs", {{"type", "array"}, {"items", outputSchema()}}}},
        {"version"});
    ordered_json schema = {{"$schema", "http://json-schema.org/draft-07/schema#"}, {"title", "texbake graph, version 1"}};
    schema.update(top);
    schema["definitions"] = definitions(r);
    return schema;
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

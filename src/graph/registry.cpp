#include "texbake/registry.h"

#include <stdexcept>

namespace texbake {

const char* paramKindName(ParamKind kind) {
    switch (kind) {
        case ParamKind::Float: return "float";
        case ParamKind::Int: return "int";
        case ParamKind::Bool: return "bool";
        case ParamKind::Enum: return "enum";
        case ParamKind::String: return "string";
        case ParamKind::Vec3: return "vector3";
        case ParamKind::Transform: return "transform";
        case ParamKind::Value: return "float|rgb literal";
        case ParamKind::Texture: return "texture (float|rgb)";
        case ParamKind::FloatTexture: return "float texture";
        case ParamKind::Mapping: return "mapping";
        case ParamKind::Range: return "[lo, hi]";
        case ParamKind::Stops: return "[[position, value], ...]";
    }
    return "?";
}

const ParamSpec* NodeType::param(const std::string& key) const {
    for (auto& p : params)
        if (p.name == key) return &p;
    return nullptr;
}

void Registry::add(NodeType type) {
    auto& list = type.isMapping ? mappings_ : textures_;
    for (auto& t : list)
        if (t.name == type.name) throw std::logic_error("node type registered twice: " + type.name);
    list.push_back(std::move(type));
}

void Registry::setRange(const std::string& name, double lo, double hi) {
    for (auto& t : textures_)
        if (t.name == name) {
            t.range = {lo, hi};
            return;
        }
    throw std::logic_error("range for an unregistered node type: " + name);
}

const NodeType* Registry::texture(const std::string& name) const {
    for (auto& t : textures_)
        if (t.name == name) return &t;
    return nullptr;
}

const NodeType* Registry::mapping(const std::string& kind) const {
    for (auto& t : mappings_)
        if (t.name == kind) return &t;
    return nullptr;
}

std::vector<std::string> Registry::textureNames() const {
    std::vector<std::string> v;
    for (auto& t : textures_) v.push_back(t.name);
    return v;
}

std::vector<std::string> Registry::mappingNames() const {
    std::vector<std::string> v;
    for (auto& t : mappings_) v.push_back(t.name);
    return v;
}

const Registry& builtinRegistry() {
    static const Registry r = [] {
        Registry reg;
        registerBuiltinNodes(reg);
        return reg;
    }();
    return r;
}

}  // namespace texbake

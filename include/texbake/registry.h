#pragma once
// The one table of node types. Parsing, validation, `texbake nodes` and the
// docs all read it, so they cannot drift apart. Each type declares its
// parameters once, as data.

#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace texbake {

class NodeBuilder;
class TextureNode;
class Mapping;

enum class ParamKind {
    Float,         ///< a number literal
    Int,           ///< an integer literal
    Bool,          ///< true / false
    Enum,          ///< one of `choices`
    String,        ///< free text (file names)
    Vec3,          ///< [x, y, z]
    Transform,     ///< an array of transform steps
    Value,         ///< a float or RGB literal
    Texture,       ///< float or RGB texture: literal, node name, or inline node
    FloatTexture,  ///< like Texture, but must be float-valued
    Mapping,       ///< a mapping node: name or inline object
    Range,         ///< [lo, hi], two finite numbers
    Stops,         ///< [[position, value], ...]: positions non-decreasing, values all float or all RGB
};

const char* paramKindName(ParamKind kind);

struct ParamSpec {
    ParamSpec() = default;
    /// A parameter in one statement: its name, kind, default and doc; the
    /// rest by the chainable setters below (`.within(0, 64)`, `.needed()`).
    ParamSpec(std::string name_, ParamKind kind_, nlohmann::json def_, std::string doc_)
        : name(std::move(name_)), kind(kind_), def(std::move(def_)), doc(std::move(doc_)) {}
    ParamSpec& within(double lo_, double hi_) {
        lo = lo_;
        hi = hi_;
        return *this;
    }
    ParamSpec& atLeast(double lo_) {
        lo = lo_;
        return *this;
    }
    ParamSpec& needed() {
        required = true;
        return *this;
    }
    ParamSpec& orInstead(std::string other) {
        required = true;
        alternative = std::move(other);
        return *this;
    }
    ParamSpec& takesPair() {
        pairAllowed = true;
        return *this;
    }

    std::string name;
    ParamKind kind = ParamKind::Float;
    nlohmann::json def;  ///< default; null means required (or "none", see doc)
    std::string doc;
    std::vector<std::string> choices;  ///< for Enum
    std::vector<int> choiceValues;     ///< for Enum: each choice's enum value (empty: its index); see enumParam
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    bool required = false;
    /// With required: another parameter that may be given instead (image:
    /// filename, or array); exactly one of the two.
    std::string alternative;
    bool pairAllowed = false;  ///< Vec3: [x, y] is taken as [x, y, 0] (a 2D pattern's period)
};

using TextureFactory = std::function<std::unique_ptr<TextureNode>(NodeBuilder&)>;
using MappingFactory = std::function<std::shared_ptr<const Mapping>(NodeBuilder&)>;

/// [lo, hi]: where a node's values lie (NodeType::range).
struct NodeRange {
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    bool bounded() const { return lo > -std::numeric_limits<double>::infinity() || hi < std::numeric_limits<double>::infinity(); }
};

struct NodeType {
    NodeType() = default;
    /// A node type in one statement: a texture (buildTexture) or a mapping
    /// (isMapping, buildMapping); the flags below by the chainable setters.
    NodeType(std::string name_, bool isMapping_, std::string doc_, std::string output_, std::vector<ParamSpec> params_,
             TextureFactory texture, MappingFactory mapping = nullptr)
        : name(std::move(name_)), isMapping(isMapping_), doc(std::move(doc_)), output(std::move(output_)),
          params(std::move(params_)), buildTexture(std::move(texture)), buildMapping(std::move(mapping)) {}
    NodeType& isPure() {
        pure = true;
        return *this;
    }
    NodeType& yieldsData() {
        linearData = true;
        return *this;
    }
    NodeType& refuses(std::string param, std::string why) {
        refusedParams.emplace_back(std::move(param), std::move(why));
        return *this;
    }

    /// The "type" string; for mappings the "kind" string (type is "mapping").
    std::string name;
    bool isMapping = false;
    std::string doc;
    std::string output;  ///< what it yields: "float", "rgb", "float or rgb (...)"
    std::vector<ParamSpec> params;
    TextureFactory buildTexture;
    MappingFactory buildMapping;
    /// Pure nodes depend on nothing but their texture inputs: when all of those
    /// are constant the node folds to a constant at compile time.
    bool pure = false;
    /// The node yields data, not colour (normal maps): integer files of it are
    /// written linear unless the output asks for sRGB.
    bool linearData = false;
    /// Parameters other nodes of its family take that this one cannot,
    /// with why (rings and wood are centred: no `period`), for the error.
    std::vector<std::pair<std::string, std::string>> refusedParams;
    /// Where every value lies with the node's parameters at their defaults,
    /// under any mapping, choice (enum, small integer), surface and magnitude:
    /// printed by `texbake nodes`, checked by the magnitude sweep
    /// (tests/textures/test_sweep.cpp). Unbounded where the node states none; set
    /// with Registry::setRange beside the node's registration.
    NodeRange range;

    const ParamSpec* param(const std::string& key) const;
};

class Registry {
  public:
    void add(NodeType type);
    /// Sets a registered texture's documented range (NodeType::range).
    void setRange(const std::string& name, double lo, double hi);
    const NodeType* texture(const std::string& name) const;
    const NodeType* mapping(const std::string& kind) const;
    const std::vector<NodeType>& textures() const { return textures_; }
    const std::vector<NodeType>& mappings() const { return mappings_; }
    std::vector<std::string> textureNames() const;
    std::vector<std::string> mappingNames() const;

  private:
    std::vector<NodeType> textures_, mappings_;
};

/// Fills `r` with every node type texbake knows.
void registerBuiltinNodes(Registry& r);

/// The registry of built-in nodes, built on first use.
const Registry& builtinRegistry();

}  // namespace texbake

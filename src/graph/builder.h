#pragma once
// What a node type's factory sees while the graph compiles: its parameters,
// already validated against the registry, and the means to compile the nodes
// and mappings they refer to.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "texbake/graph.h"
#include "mappings/mapping.h"
#include "core/program.h"
#include "texbake/registry.h"
#include "texbake/vecmath.h"

namespace texbake {

class Compiler;

class NodeBuilder {
  public:
    NodeBuilder(Compiler& c, const NodeType& type, const nlohmann::json& node, std::string pointer)
        : compiler_(c), type_(type), node_(node), pointer_(std::move(pointer)) {}

    /// True when the graph gives the parameter (false: the default applies).
    bool has(const std::string& key) const;

    double number(const std::string& key) const;
    /// number(key) as a float, saturated at ±float's largest (core/finite.h).
    float floatNumber(const std::string& key) const;
    int integer(const std::string& key) const;
    bool boolean(const std::string& key) const;
    std::string choice(const std::string& key) const;
    /// The enum value the registry bound to the chosen string (enumParam).
    template <typename E>
    E choiceAs(const std::string& key) const {
        return static_cast<E>(choiceValue(key));
    }
    int choiceValue(const std::string& key) const;
    std::string string(const std::string& key) const;
    Vec3 vec3(const std::string& key) const;
    Transform transform(const std::string& key) const;
    /// A Range parameter's [lo, hi].
    std::pair<double, double> range(const std::string& key) const;
    /// A literal parameter as written (or its default), already checked.
    const nlohmann::json& literal(const std::string& key) const;
    /// A float (1 entry) or RGB (3 entries) literal.
    std::vector<float> value(const std::string& key) const;

    /// Compiles the texture parameter into the current program.
    Input texture(const std::string& key);
    /// Like texture(), but the node must be float-valued.
    Input floatTexture(const std::string& key);
    /// Compiles the texture parameter as a separate program, to be evaluated
    /// at points of the node's own choosing (supersampling).
    /// `factor`: how many times per sample the node will run it (for the
    /// samples-per-pixel limit of nested supersampling); `pointSampled`:
    /// every node in it with its antialiasing off, as `render --reference`.
    std::shared_ptr<const Program> subprogram(const std::string& key, int factor, bool pointSampled = false);
    /// Records a file the graph reads (outputs may never overwrite one).
    void addInputFile(const std::string& path);

    std::shared_ptr<const Mapping> mapping2D(const std::string& key = "mapping");
    std::shared_ptr<const Mapping> mapping3D(const std::string& key = "mapping");
    /// A 2D or a 3D mapping, whichever the graph gives (absent: uv).
    std::shared_ptr<const Mapping> mappingAny(const std::string& key = "mapping");

    /// `render --reference`, or inside a point-sampled sub-program (an
    /// antialias node's `inside: point`): every antialiasing off.
    bool reference() const;
    const std::filesystem::path& graphDir() const;
    /// The graph being compiled (its in-memory images: Graph::array).
    const Graph& graph() const;
    /// The JSON Pointer of the node, or of one of its parameters.
    std::string pointer(const std::string& key = "") const;
    /// "graph.json: /nodes/n/key": where an error found after compiling
    /// (while baking) is reported.
    std::string location(const std::string& key = "") const;
    [[noreturn]] void fail(const std::string& key, const std::string& message) const;
    /// The node repeats (a texture with a non-zero period): the graph's
    /// MIP-mapped outputs then wrap "periodic" unless they say otherwise.
    void repeats() const;
    /// The bounds the graph is compiled under (CompileOptions::limits).
    const Limits& limits() const;

    /// For constant folding: every texture input seen so far was constant,
    /// and no mapping or sub-program was requested.
    bool dependsOnlyOnConstants() const { return onlyConstants_; }
    const std::vector<Input>& inputs() const { return inputs_; }

  private:
    const nlohmann::json* get(const std::string& key) const;
    const ParamSpec& spec(const std::string& key) const;
    /// The parameter's value as given, else its spec's default.
    const nlohmann::json& valueOrDefault(const std::string& key) const;

    Compiler& compiler_;
    const NodeType& type_;
    const nlohmann::json& node_;
    std::string pointer_;
    bool onlyConstants_ = true;
    std::vector<Input> inputs_;
};

/// An Enum parameter whose choices are bound to the values of E once, here:
/// factories read them typed with NodeBuilder::choiceAs<E>, never by string.
template <typename E>
ParamSpec enumParam(std::string name, const std::string& def, std::string doc,
                    const std::vector<std::pair<std::string, E>>& choices) {
    ParamSpec s{std::move(name), ParamKind::Enum, def, std::move(doc)};
    for (const auto& [text, value] : choices) {
        s.choices.push_back(text);
        s.choiceValues.push_back(static_cast<int>(value));
    }
    return s;
}

/// Checks a literal parameter value against its spec; throws at `pointer`.
void checkLiteral(const ParamSpec& spec, const nlohmann::json& value, const std::string& pointer);

/// Escapes a key for use in a JSON Pointer (RFC 6901: ~ → ~0, / → ~1).
std::string pointerEscape(const std::string& key);

/// Throws at pointer/KEY for a key of `obj` not in `allowed` ("unknown key
/// ... in WHAT", with the closest allowed key).
void checkKeys(const nlohmann::json& obj, const std::string& pointer, const std::vector<std::string>& allowed,
               const std::string& what);

/// Short human description of a JSON value's type ("a string", "an array of 2").
std::string describeJson(const nlohmann::json& v);

}  // namespace texbake

#pragma once
// Internal: turns the validated graph document into a Program.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "graph/builder.h"

namespace texbake {

/// State shared by a compiler and the compilers of its sub-programs.
struct CompileShared {
    const Graph* graph = nullptr;
    const Registry* registry = nullptr;
    CompileOptions options;
    std::map<std::string, std::shared_ptr<const Mapping>> mappings;  ///< by pointer
    std::vector<NamedMapping>* mappingList = nullptr;
    std::vector<std::string> stack;  ///< pointers being compiled, for cycle detection
    /// Samples per pixel the node being compiled is evaluated at (nested
    /// supersampling multiplies), checked against options.limits.samplesPerPixel.
    long long samplesPerPixel = 1;
    std::vector<std::string>* inputFiles = nullptr;  ///< images the graph reads
    bool tileable = false;  ///< a compiled node said it repeats (NodeBuilder::repeats)
};



class Compiler {
  public:
    Compiler(CompileShared& shared, Program& program) : shared_(shared), program_(program) {}

    /// Compiles the texture given by `value` (found at `pointer`).
    Input texture(const nlohmann::json& value, const std::string& pointer);
    /// The mapping `value` names or holds (absent: uv, or solid for a 3D
    /// want); it must be of the dimension wanted.
    enum class Dim { Two, Three, Either };
    std::shared_ptr<const Mapping> mapping(const nlohmann::json* value, const std::string& pointer, Dim want);
    /// Compiles `value` as its own program, evaluated `factor` times per
    /// sample; `pointSampled`: with every antialiasing in it off.
    std::shared_ptr<const Program> subprogram(const nlohmann::json& value, const std::string& pointer, int factor,
                                              bool pointSampled);
    /// `render --reference`, or inside a point-sampled sub-program.
    bool pointSampled() const { return pointSampled_ || shared_.options.reference; }
    CompileShared& sharedState() { return shared_; }

    bool isConstant(Input i) const { return program_.step(i.slot).node->isConstant(); }
    const CompileShared& shared() const { return shared_; }

  private:
    Input node(const nlohmann::json& node, const std::string& pointer);
    Input constant(std::vector<float> value, const std::string& pointer);

    CompileShared& shared_;
    Program& program_;
    std::map<std::string, Input> memo_;  ///< by pointer: shared nodes run once
    bool pointSampled_ = false;
};

/// The texture node holding a literal value.
std::unique_ptr<TextureNode> makeConstantNode(std::vector<float> value);

/// Validates every node of /nodes (reachable or not): types, keys, literal
/// kinds, that named references exist.
void checkAllNodes(const Graph& graph, const Registry& registry, const Limits& limits);

}  // namespace texbake

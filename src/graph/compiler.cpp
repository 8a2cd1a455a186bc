// Compiling graph nodes: name resolution, inline nodes, float/RGB typing,
// cycle detection, sharing and constant folding.

#include "core/finite.h"
#include "graph/compiler.h"

#include "texbake/error.h"
#include "core/limits.h"

namespace texbake {

using nlohmann::json;

namespace {


std::string nodeLabel(const std::string& pointer) {
    // "/nodes/a" -> "a"; inline nodes keep their full pointer.
    const std::string prefix = "/nodes/";
    if (pointer.rfind(prefix, 0) == 0 && pointer.find('/', prefix.size()) == std::string::npos)
        return pointer.substr(prefix.size());
    return pointer;
}

const json& nodesOf(const Graph& g) {
    static const json empty = json::object();
    auto it = g.doc().find("nodes");
    return it != g.doc().end() ? *it : empty;
}

std::vector<std::string> nodeNames(const Graph& g) {
    std::vector<std::string> names;
    for (auto it = nodesOf(g).begin(); it != nodesOf(g).end(); ++it) names.push_back(it.key());
    return names;
}

[[noreturn]] void unknownNode(const Graph& g, const std::string& name, const std::string& pointer) {
    throw Error(pointer, "no node named \"" + name + "\"" + didYouMean(name, nodeNames(g)));
}

const NodeType& lookupType(const Registry& r, const json& node, const std::string& pointer) {
    auto t = node.find("type");
    if (t == node.end()) throw Error(pointer, "node has no \"type\"");
    if (!t->is_string()) throw Error(pointer + "/type", "expected a string, got " + describeJson(*t));
    std::string type = t->get<std::string>();
    if (type == "mapping") {
        auto k = node.find("kind");
        if (k == node.end()) throw Error(pointer, "mapping has no \"kind\"");
        if (!k->is_string()) throw Error(pointer + "/kind", "expected a string, got " + describeJson(*k));
        const NodeType* m = r.mapping(k->get<std::string>());
        if (!m) {
            std::string list;
            for (auto& n : r.mappingNames()) list += (list.empty() ? "" : ", ") + n;
            throw Error(pointer + "/kind", "unknown mapping kind \"" + k->get<std::string>() + "\"" +
                                               didYouMean(k->get<std::string>(), r.mappingNames()) +
                                               " (choices: " + list + ")");
        }
        return *m;
    }
    const NodeType* nt = r.texture(type);
    if (!nt) {
        auto names = r.textureNames();
        names.push_back("mapping");
        throw Error(pointer + "/type", "unknown node type \"" + type + "\"" + didYouMean(type, names) +
                                           " (see `texbake nodes`)");
    }
    return *nt;
}

void checkNode(const Graph& g, const Registry& r, const json& node, const std::string& pointer, size_t depth,
               const Limits& limits);

void checkReference(const Graph& g, const Registry& r, const ParamSpec& spec, const json& v,
                    const std::string& pointer, size_t depth, const Limits& limits) {
    bool isMapping = spec.kind == ParamKind::Mapping;
    if (v.is_string()) {
        const std::string name = v.get<std::string>();
        auto it = nodesOf(g).find(name);
        if (it == nodesOf(g).end()) unknownNode(g, name, pointer);
        return;
    }
    if (v.is_object()) {
        checkNode(g, r, v, pointer, depth + 1, limits);
        return;
    }
    if (!isMapping && v.is_number()) {
        checkLiteral(ParamSpec{spec.name, ParamKind::Value, 0, ""}, v, pointer);
        return;
    }
    if (!isMapping && v.is_array() && v.size() == 3) {
        checkLiteral(ParamSpec{spec.name, ParamKind::Value, 0, ""}, v, pointer);
        return;
    }
    if (isMapping)
        throw Error(pointer, "expected a mapping: a node name or an inline {\"type\": \"mapping\", ...}, got " +
                                 describeJson(v));
    throw Error(pointer, "expected a texture: a number, [r, g, b], a node name or an inline node, got " +
                             describeJson(v));
}

void checkNode(const Graph& g, const Registry& r, const json& node, const std::string& pointer, size_t depth,
               const Limits& limits) {
    if (depth > size_t(limits.depth))
        throw Error(pointer, "inline nodes nest deeper than " + std::to_string(size_t(limits.depth)) + " levels");
    if (!node.is_object()) throw Error(pointer, "expected a node object, got " + describeJson(node));
    const NodeType& type = lookupType(r, node, pointer);
    for (auto it = node.begin(); it != node.end(); ++it) {
        const std::string& key = it.key();
        if (key == "type" || (type.isMapping && key == "kind")) continue;
        std::string kp = pointer + "/" + pointerEscape(key);
        const ParamSpec* spec = type.param(key);
        if (!spec) {
            for (auto& [name, why] : type.refusedParams)
                if (name == key) throw Error(kp, type.name + " takes no " + key + ": " + why);
            std::vector<std::string> names;
            for (auto& p : type.params) names.push_back(p.name);
            std::string what = type.isMapping ? "mapping kind " + type.name : type.name;
            // pbrt spells uscale, vscale, udelta, vdelta, v1, v2 on the texture;
            // here they are the mapping's: say so, with the two-line fix.
            if (!type.isMapping && type.param("mapping"))
                for (const NodeType& m : r.mappings())
                    if (m.param(key))
                        throw Error(kp, "\"" + key + "\" is a parameter of the " + m.name + " mapping, not of " +
                                            type.name + " (pbrt writes it on the texture): give " + type.name +
                                            " \"mapping\": {\"type\": \"mapping\", \"kind\": \"" + m.name +
                                            "\", \"" + key + "\": " + it.value().dump() + "} instead");
            throw Error(kp, "unknown parameter \"" + key + "\" for " + what + didYouMean(key, names));
        }
        switch (spec->kind) {
            case ParamKind::Texture:
            case ParamKind::FloatTexture:
            case ParamKind::Mapping: checkReference(g, r, *spec, it.value(), kp, depth, limits); break;
            default: checkLiteral(*spec, it.value(), kp);
        }
    }
    for (auto& p : type.params)
        if (p.required && !node.contains(p.name)) {
            if (p.alternative.empty() || !node.contains(p.alternative))
                throw Error(pointer, type.name + " needs \"" + p.name + "\" (" + p.doc + ")");
        } else if (p.required && !p.alternative.empty() && node.contains(p.alternative)) {
            throw Error(pointer, type.name + " takes \"" + p.name + "\" or \"" + p.alternative + "\", not both");
        }
}

class ConstantNode final : public TextureNode {
  public:
    explicit ConstantNode(std::vector<float> v) : value_(std::move(v)) { setChannels(int(value_.size())); }
    void eval(EvalContext&, const SampleBatch& b, Channels out) const override {
        for (int c = 0; c < out.count; ++c)
            for (size_t i = 0; i < b.n; ++i) out.c[c][i] = value_[c];
    }
    bool isConstant() const override { return true; }
    unsigned reads() const override { return 0; }
    bool hasSurfaceGradient(const Program&) const override { return value_.size() == 1; }
    void evalSurfaceGradient(EvalContext&, const Program&, const SampleBatch& b, float* value, float* ddu,
                             float* ddv) const override {
        for (size_t i = 0; i < b.n; ++i) {
            value[i] = value_[0];
            ddu[i] = ddv[i] = 0;
        }
    }

  private:
    std::vector<float> value_;
};

}  // namespace

std::unique_ptr<TextureNode> makeConstantNode(std::vector<float> value) {
    return std::make_unique<ConstantNode>(std::move(value));
}

void checkAllNodes(const Graph& g, const Registry& r, const Limits& limits) {
    auto it = g.doc().find("nodes");
    if (it == g.doc().end()) return;
    if (!it->is_object()) throw Error("/nodes", "expected an object of named nodes, got " + describeJson(*it));
    if ((long long)it->size() > limits.nodes)
        throw Error("/nodes", "the graph has " + std::to_string(it->size()) + " nodes, over the limit of " +
                                  std::to_string(limits.nodes) + " (" + option("limit", "nodes=N") + ")");
    for (auto n = it->begin(); n != it->end(); ++n)
        checkNode(g, r, n.value(), "/nodes/" + pointerEscape(n.key()), 0, limits);
}

Input Compiler::constant(std::vector<float> value, const std::string& pointer) {
    auto m = memo_.find(pointer);
    if (m != memo_.end()) return m->second;
    Input in = program_.addStep(makeConstantNode(std::move(value)), pointer);
    memo_[pointer] = in;
    return in;
}

Input Compiler::texture(const json& v, const std::string& pointer) {
    // A literal beyond float's range saturates there (1e199 was +inf).
    auto f = [](const json& x) { return saturateToFloat(x.get<double>()); };
    if (v.is_number()) return constant({f(v)}, pointer);
    if (v.is_array()) return constant({f(v[0]), f(v[1]), f(v[2])}, pointer);
    if (v.is_string()) {
        const std::string name = v.get<std::string>();
        auto it = nodesOf(*shared_.graph).find(name);
        if (it == nodesOf(*shared_.graph).end()) unknownNode(*shared_.graph, name, pointer);
        return node(*it, "/nodes/" + pointerEscape(name));
    }
    return node(v, pointer);
}

Input Compiler::node(const json& n, const std::string& pointer) {
    auto m = memo_.find(pointer);
    if (m != memo_.end()) return m->second;
    auto& stack = shared_.stack;
    for (size_t i = 0; i < stack.size(); ++i) {
        if (stack[i] != pointer) continue;
        std::string cycle;
        for (size_t j = i; j < stack.size(); ++j) cycle += nodeLabel(stack[j]) + " -> ";
        throw Error(pointer, "cycle: " + cycle + nodeLabel(pointer));
    }
    if (stack.size() > size_t(shared_.options.limits.depth))
        throw Error(pointer, "the graph nests deeper than " + std::to_string(size_t(shared_.options.limits.depth)) + " nodes");
    const NodeType& type = lookupType(*shared_.registry, n, pointer);
    if (type.isMapping)
        throw Error(pointer, "\"" + nodeLabel(pointer) + "\" is a mapping, not a texture");
    stack.push_back(pointer);
    NodeBuilder b(*this, type, n, pointer);
    std::unique_ptr<TextureNode> built = type.buildTexture(b);
    stack.pop_back();

    if (type.pure && b.dependsOnlyOnConstants()) {
        // Fold: evaluate once on a one-sample batch, keep the value.
        ProgramScratch scratch;
        scratch.slots.resize(program_.stepCount());
        scratch.capacity = 1;
        SampleBatch one;
        one.resize(1);
        EvalContext ctx(scratch);
        for (Input in : b.inputs()) {
            scratch.slots[in.slot].resize(in.channels);
            Channels ch{{nullptr, nullptr, nullptr}, in.channels};
            for (int c = 0; c < in.channels; ++c) ch.c[c] = &scratch.slots[in.slot][c];
            // Constants ignore the batch; ch's stride is 1 since n == 1.
            program_.step(in.slot).node->eval(ctx, one, ch);
        }
        std::vector<float> value(built->channels());
        Channels out{{nullptr, nullptr, nullptr}, built->channels()};
        for (int c = 0; c < built->channels(); ++c) out.c[c] = &value[c];
        built->eval(ctx, one, out);
        built = makeConstantNode(std::move(value));
    }
    Input in = program_.addStep(std::move(built), pointer);
    memo_[pointer] = in;
    return in;
}

std::shared_ptr<const Mapping> Compiler::mapping(const json* v, const std::string& pointer, Dim want) {
    const bool want3D = want == Dim::Three;
    const Registry& r = *shared_.registry;
    std::string key = pointer;
    const json* node = v;
    if (v && v->is_string()) {
        const std::string name = v->get<std::string>();
        auto it = nodesOf(*shared_.graph).find(name);
        if (it == nodesOf(*shared_.graph).end()) unknownNode(*shared_.graph, name, pointer);
        key = "/nodes/" + pointerEscape(name);
        node = &*it;
    }
    auto memo = shared_.mappings.find(key);
    std::shared_ptr<const Mapping> m;
    if (memo != shared_.mappings.end()) {
        m = memo->second;
    } else if (!node) {
        // Absent: uv for 2D textures, solid identity for 3D ones.
        static const json uv = {{"type", "mapping"}, {"kind", "uv"}};
        static const json solid = {{"type", "mapping"}, {"kind", "solid"}};
        const json& d = want3D ? solid : uv;
        NodeBuilder b(*this, *r.mapping(want3D ? "solid" : "uv"), d, pointer);
        m = r.mapping(want3D ? "solid" : "uv")->buildMapping(b);
        shared_.mappings[key] = m;
    } else {
        const NodeType& type = lookupType(r, *node, key);
        if (!type.isMapping)
            throw Error(pointer, "\"" + nodeLabel(key) + "\" is a " + type.name + " texture, not a mapping");
        NodeBuilder b(*this, type, *node, key);
        m = type.buildMapping(b);
        shared_.mappings[key] = m;
        if (shared_.mappingList) shared_.mappingList->push_back({key, m});
    }
    if (want != Dim::Either && m->is3D() != want3D)
        throw Error(pointer, std::string("this texture needs a ") + (want3D ? "3D mapping (kind solid)" :
                                                                              "2D mapping (uv, spherical, cylindrical or planar)") +
                                 ", but \"" + nodeLabel(key) + "\" is " + (m->is3D() ? "3D" : "2D"));
    return m;
}

std::shared_ptr<const Program> Compiler::subprogram(const json& v, const std::string& pointer, int factor,
                                                   bool pointSampled) {
    const long long before = shared_.samplesPerPixel;
    shared_.samplesPerPixel = before * factor;
    if (shared_.samplesPerPixel > shared_.options.limits.samplesPerPixel)
        throw Error(pointer, "nested supersampling would take " + std::to_string(shared_.samplesPerPixel) +
                                 " samples per pixel, over the limit of " + std::to_string(shared_.options.limits.samplesPerPixel));
    auto prog = std::make_shared<Program>();
    Compiler sub(shared_, *prog);
    sub.pointSampled_ = pointSampled_ || pointSampled;
    prog->addRoot(sub.texture(v, pointer));
    shared_.samplesPerPixel = before;
    return prog;
}

// NodeBuilder's graph-valued accessors live here, next to the compiler.

Input NodeBuilder::texture(const std::string& key) {
    const json& v = valueOrDefault(key);
    Input in = compiler_.texture(v, pointer(key));
    if (!compiler_.isConstant(in)) onlyConstants_ = false;
    inputs_.push_back(in);
    return in;
}

Input NodeBuilder::floatTexture(const std::string& key) {
    Input in = texture(key);
    if (in.channels != 1) {
        const json* v = get(key);
        std::string what = v && v->is_string() ? "\"" + v->get<std::string>() + "\" is" : "the value is";
        fail(key, "expects a float texture, but " + what + " RGB");
    }
    return in;
}

std::shared_ptr<const Program> NodeBuilder::subprogram(const std::string& key, int factor, bool pointSampled) {
    onlyConstants_ = false;
    return compiler_.subprogram(valueOrDefault(key), pointer(key), factor, pointSampled);
}

void NodeBuilder::addInputFile(const std::string& path) {
    if (compiler_.sharedState().inputFiles) compiler_.sharedState().inputFiles->push_back(path);
}

std::shared_ptr<const Mapping> NodeBuilder::mapping2D(const std::string& key) {
    onlyConstants_ = false;
    return compiler_.mapping(get(key), pointer(key), Compiler::Dim::Two);
}

std::shared_ptr<const Mapping> NodeBuilder::mapping3D(const std::string& key) {
    onlyConstants_ = false;
    return compiler_.mapping(get(key), pointer(key), Compiler::Dim::Three);
}

std::shared_ptr<const Mapping> NodeBuilder::mappingAny(const std::string& key) {
    onlyConstants_ = false;
    return compiler_.mapping(get(key), pointer(key), Compiler::Dim::Either);
}

bool NodeBuilder::reference() const { return compiler_.pointSampled(); }
const std::filesystem::path& NodeBuilder::graphDir() const { return compiler_.shared().graph->dir(); }
const Graph& NodeBuilder::graph() const { return *compiler_.shared().graph; }
std::string NodeBuilder::location(const std::string& key) const {
    return compiler_.shared().graph->name() + ": " + pointer(key);
}

}  // namespace texbake

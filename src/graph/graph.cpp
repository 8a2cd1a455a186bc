// Reading graph files, `--set` overrides, and the top level of the format:
// resolution, surface, camera, background, outputs.

#include "texbake/graph.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <map>
#include <fstream>

#include "core/finite.h"
#include "graph/builder.h"
#include "graph/format.h"
#include "graph/compiler.h"
#include "graph/outputs.h"
#include "io/formats.h"
#include "texbake/error.h"
#include "core/limits.h"
#include "core/text_formats.h"

namespace texbake {


using nlohmann::json;

namespace {

void lineColumn(const std::string& text, size_t byte, size_t& line, size_t& col) {
    line = 1;
    col = 1;
    for (size_t i = 0; i < byte && i < text.size(); ++i) {
        if (text[i] == '\n') {
            ++line;
            col = 1;
        } else {
            ++col;
        }
    }
}

double finiteNumber(const json& v, const std::string& pointer) {
    if (!v.is_number()) throw Error(pointer, "expected a number, got " + describeJson(v));
    double x = v.get<double>();
    if (!std::isfinite(x)) throw Error(pointer, "expected a finite number, got " + v.dump());
    return x;
}

Vec3 vec3(const json& v, const std::string& pointer) {
    if (!v.is_array() || v.size() != 3) throw Error(pointer, "expected [x, y, z], got " + describeJson(v));
    return {finiteNumber(v[0], pointer + "/0"), finiteNumber(v[1], pointer + "/1"),
            finiteNumber(v[2], pointer + "/2")};
}

Surface parseSurface(const json& s) {
    Surface surf;
    if (s.is_null()) return surf;
    if (!s.is_object()) throw Error("/surface", "expected {\"shape\": ...}, got " + describeJson(s));
    std::string shape = "plane";
    if (s.contains("shape")) {
        if (!s["shape"].is_string()) throw Error("/surface/shape", "expected a string, got " + describeJson(s["shape"]));
        shape = s["shape"].get<std::string>();
    }
    const format::ShapeKeys* row = nullptr;
    for (const format::ShapeKeys& k : format::kShapes)
        if (k.shape == shape) row = &k;
    if (!row)
        throw Error("/surface/shape", "unknown shape \"" + shape + "\"" + didYouMean(shape, format::shapeNames()) +
                                          " (choices: " + format::joinWords(format::shapeNames()) + ")");
    surf.shape = row->kind;
    checkKeys(s, "/surface", row->keys, "a " + shape + " surface");
    if (s.contains("radius")) {
        surf.radius = finiteNumber(s["radius"], "/surface/radius");
        if (!(surf.radius > 0)) throw Error("/surface/radius", "the radius must be positive");
    }
    if (s.contains("zmin")) surf.zmin = finiteNumber(s["zmin"], "/surface/zmin");
    if (s.contains("zmax")) surf.zmax = finiteNumber(s["zmax"], "/surface/zmax");
    if (surf.shape == Shape::Cylinder && surf.zmin == surf.zmax)
        throw Error("/surface", "the cylinder needs zmin != zmax");
    if (s.contains("outline")) {
        const json& o = s["outline"];
        const std::string v = o.is_string() ? o.get<std::string>() : "";
        if (v == "hard") surf.hardOutline = true;
        else if (v != "smooth")
            throw Error("/surface/outline", (o.is_string() ? "unknown value \"" + v + "\"" : "expected a string, got " + describeJson(o)) +
                                                didYouMean(v, format::kOutlines) + " (choices: " +
                                                format::joinWords(format::kOutlines) + ")");
    }
    return surf;
}

std::optional<Camera> parseCamera(const json& c) {
    if (c.is_null()) return std::nullopt;
    if (!c.is_object()) throw Error("/camera", "expected null or a camera object, got " + describeJson(c));
    checkKeys(c, "/camera", format::kCameraKeys, "the camera");
    if (!c.contains("type") || c["type"] != format::kCameraTypes[0])
        throw Error("/camera/type", "the only camera type is \"perspective\"");
    Camera cam;
    if (c.contains("eye")) cam.eye = vec3(c["eye"], "/camera/eye");
    if (c.contains("look_at")) cam.lookAt = vec3(c["look_at"], "/camera/look_at");
    if (c.contains("up")) cam.up = vec3(c["up"], "/camera/up");
    if (c.contains("fov")) cam.fovDegrees = finiteNumber(c["fov"], "/camera/fov");
    if (!(cam.fovDegrees > 0 && cam.fovDegrees < 180)) throw Error("/camera/fov", "fov must be in (0, 180) degrees");
    Vec3 forward = cam.lookAt - cam.eye;
    if (length(forward) == 0) throw Error("/camera/look_at", "look_at must differ from eye");
    if (length(cross(normalize(forward), normalize(cam.up))) < 1e-9)
        throw Error("/camera/up", "up must not be parallel to the viewing direction");
    return cam;
}

}  // namespace

Graph Graph::parse(const std::string& text, const std::string& name, const std::filesystem::path& dir) {
    Graph g;
    g.text_ = text;
    g.name_ = name;
    g.dir_ = dir;
    try {
        g.doc_ = json::parse(text);
    } catch (const json::parse_error& e) {
        size_t line, col;
        lineColumn(text, e.byte == 0 ? 0 : e.byte - 1, line, col);
        std::string msg = e.what();
        // nlohmann's text is "[json.exception.parse_error.101] parse error at line L, column C: what"
        auto colon = msg.find(": ", msg.find("parse error"));
        if (colon != std::string::npos) msg = msg.substr(colon + 2);
        throw Error(name + ":" + std::to_string(line) + ":" + std::to_string(col), "JSON syntax error: " + msg);
    } catch (const json::exception& e) {
        // nlohmann reports number overflow (1e999) without a position.
        std::string msg = e.what();
        auto bracket = msg.find("] ");
        if (bracket != std::string::npos) msg = msg.substr(bracket + 2);
        throw Error(name, "JSON error: " + msg + " (numbers must be finite)");
    }
    if (!g.doc_.is_object()) throw Error(name, "a graph is a JSON object, got " + describeJson(g.doc_));
    return g;
}

Graph Graph::load(const std::filesystem::path& file, long long maxBytes) {
    std::error_code ec;
    if (std::filesystem::is_directory(file, ec)) throw Error(file.string(), "is a directory, not a graph file");
    std::ifstream in(file, std::ios::binary);
    if (!in) throw Error(file.string(), "cannot open: " + std::string(std::strerror(errno)));
    // An empty folder means the current one: paths then read "x.png", not "./x.png".
    return parse(readLimited(in, file.string(), "graph file", maxBytes), file.string(), file.parent_path());
}

json Graph::parseAssignment(const std::string& assignment, std::vector<std::string>& parts) {
    const std::string where = option("set", assignment);
    auto eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0) throw Error(where, "expected NODE.PARAM=JSON");
    std::string path = assignment.substr(0, eq), valueText = assignment.substr(eq + 1);
    json value;
    try {
        value = json::parse(valueText);
    } catch (const json::parse_error& e) {
        // A bare word is taken as a string (--set checks.aamode=none); text
        // that starts like JSON but is not is an error, shown as given.
        const char c = valueText.empty() ? '\0' : valueText[0];
        if (valueText.empty() || std::strchr("[{\"-+.0123456789", c)) {
            // A number JSON does not spell (.5, +2, 5.): name the JSON spelling.
            char* end = nullptr;
            const double d = std::strtod(valueText.c_str(), &end);
            if (!valueText.empty() && end && *end == '\0' && std::isfinite(d) &&
                valueText.find_first_of("xXnN") == std::string::npos) {
                const json spelled = d == std::floor(d) && std::abs(d) < 1e15 ? json(int64_t(d)) : json(d);
                throw Error(where, "the value " + valueText + " is not valid JSON; did you mean " + spelled.dump() + "?");
            }
            std::string why = e.what();
            if (auto p = why.find("syntax error"); p != std::string::npos) why = why.substr(p);
            throw Error(where, "the value " + (valueText.empty() ? std::string("(empty)") : valueText) +
                                   " is not valid JSON: " + why);
        }
        value = valueText;
    } catch (const json::exception&) {
        // 1e999: JSON syntax, but beyond a double (numbers must be finite).
        throw Error(where, "the value " + valueText + " is not a finite number (numbers must be finite)");
    }
    parts.clear();
    size_t start = 0;
    for (size_t dot; (dot = path.find('.', start)) != std::string::npos; start = dot + 1)
        parts.push_back(path.substr(start, dot - start));
    parts.push_back(path.substr(start));
    if (parts.size() < 2) throw Error(where, "expected NODE.PARAM=JSON (a node name, a dot, a parameter)");
    return value;
}

void Graph::set(const std::string& assignment) {
    const std::string where = option("set", assignment);
    std::vector<std::string> parts;
    const json value = parseAssignment(assignment, parts);
    // outputs.N.KEY: a key of the N-th output (from 0), e.g. outputs.0.dtype.
    // (Parameter names are never numbers, so a node called "outputs" is not
    // shadowed for its own parameters.)
    if (parts[0] == "outputs" && !parts[1].empty() && parts[1].find_first_not_of("0123456789") == std::string::npos) {
        json& outs = doc_["outputs"];
        const size_t n = outs.is_array() ? outs.size() : 0;
        if (parts.size() != 3)
            throw Error(where, "expected outputs.N.KEY=JSON (an output's index, a dot, one of its keys)");
        if (parts[1].size() > 9 || std::stoul(parts[1]) >= n)
            throw Error(where, "the graph has " + std::to_string(n) + " output" + (n == 1 ? "" : "s") +
                                   (n ? " (outputs.0 to outputs." + std::to_string(n - 1) + ")" : ""));
        json& o = outs[std::stoul(parts[1])];
        if (!o.is_object()) throw Error(where, "output " + parts[1] + " is not an object");
        o[parts[2]] = value;  // checked like the file's own keys when the graph compiles
        overrides_.push_back(assignment);
        return;
    }
    json& nodes = doc_["nodes"];
    if (!nodes.is_object() || !nodes.contains(parts[0])) {
        std::vector<std::string> names;
        if (nodes.is_object())
            for (auto it = nodes.begin(); it != nodes.end(); ++it) names.push_back(it.key());
        throw Error(where, "no node named \"" + parts[0] + "\"" + didYouMean(parts[0], names));
    }
    json* target = &nodes[parts[0]];
    for (size_t i = 1; i + 1 < parts.size(); ++i) {
        if (!target->is_object() || !target->contains(parts[i]) || !(*target)[parts[i]].is_object())
            throw Error(where, "\"" + parts[i] + "\" is not an inline node of " + parts[i - 1]);
        target = &(*target)[parts[i]];
    }
    if (!target->is_object()) throw Error(where, parts[0] + " is not a node object");
    (*target)[parts.back()] = value;
    overrides_.push_back(assignment);
}

CompiledGraph::CompiledGraph() : program(std::make_unique<Program>()) {}
CompiledGraph::~CompiledGraph() = default;

static std::unique_ptr<CompiledGraph> compileDocument(const Graph& graph, const CompileOptions& options);

std::unique_ptr<CompiledGraph> compile(const Graph& graph, const CompileOptions& options) {
    try {
        return compileDocument(graph, options);
    } catch (const Error& e) {
        // Name the file in front of the JSON Pointer: "graph.json: /nodes/a: ...".
        if (e.where().rfind(graph.name(), 0) == 0) throw;
        throw Error(e.rawWhere().empty() ? graph.name() : graph.name() + ": " + e.rawWhere(), e.rawMessage());
    }
}

/// The top level's scene: resolution, surface, camera, background.
static void parseScene(const json& doc, CompiledGraph& out) {
    if (doc.contains("resolution")) {
        const json& r = doc["resolution"];
        if (!r.is_array() || r.size() != 2 || !r[0].is_number_integer() || !r[1].is_number_integer() ||
            r[0].get<int64_t>() <= 0 || r[1].get<int64_t>() <= 0)
            throw Error("/resolution", "expected [width, height], two positive integers, got " + r.dump());
        if (r[0].get<int64_t>() > kMaxSide || r[1].get<int64_t>() > kMaxSide)
            throw Error("/resolution", "each side must be at most " + std::to_string(kMaxSide) + " pixels");
        out.scene.width = int(r[0].get<int64_t>());
        out.scene.height = int(r[1].get<int64_t>());
    }
    out.scene.surface = parseSurface(doc.contains("surface") ? doc["surface"] : json());
    out.scene.camera = parseCamera(doc.contains("camera") ? doc["camera"] : json());
    if (doc.contains("background")) {
        const json& b = doc["background"];
        if (b.is_number()) {
            float v = saturateToFloat(finiteNumber(b, "/background"));  // beyond float's range: saturated
            out.background[0] = out.background[1] = out.background[2] = v;
        } else {
            Vec3 v = vec3(b, "/background");
            out.background[0] = saturateToFloat(v.x);
            out.background[1] = saturateToFloat(v.y);
            out.background[2] = saturateToFloat(v.z);
        }
    }
}

/// The outputs a run writes: the graph's, or only the node option's (to the
/// file option's file), each with the run's dtype / encoding applied. Errors
/// name those options by option() (the command line spells them as flags).
static std::vector<OutputSpec> selectOutputs(const json& doc, const CompileOptions& options) {
    std::vector<OutputSpec> outputs;
    if (!options.onlyNode.empty()) {
        // The graph's own output of that node, if it has one, lends its dtype,
        // encoding and compression (where the file's format holds them).
        json o = {{"node", options.onlyNode}};
        if (doc.contains("outputs") && doc["outputs"].is_array())
            for (const json& g : doc["outputs"])
                if (g.is_object() && g.value("node", json()) == options.onlyNode) {
                    o = g;
                    break;
                }
        if (!options.onlyFile.empty()) o = retarget(o, options.onlyFile);
        else o.erase("file");
        outputs.push_back(parseOutput(withOverrides(o, options), option("node"), false));
    } else {
        if (!doc.contains("outputs")) throw Error("/outputs", "the graph has no outputs (or use " + option("node", "NAME") + ")");
        const json& outs = doc["outputs"];
        if (!outs.is_array()) throw Error("/outputs", "expected an array of outputs, got " + describeJson(outs));
        if (outs.empty()) throw Error("/outputs", "the graph has no outputs (or use " + option("node", "NAME") + ")");
        for (size_t i = 0; i < outs.size(); ++i) {
            const std::string pointer = "/outputs/" + std::to_string(i);
            OutputSpec o = parseOutput(outs[i], pointer, true);  // the graph's own output is valid as written
            if (!options.onlyFile.empty() && outs.size() == 1) {
                o = parseOutput(withOverrides(retarget(outs[i], options.onlyFile), options), option("file"), true);
                o.pointer = "/outputs/0";
            } else if (!options.format.empty() && outs[i].is_object() && outs[i].value("file", json()).is_string()) {
                // render --format: the file in that format, its dtype and
                // compression giving way where the format lacks them, as for -o.
                std::filesystem::path f = outs[i]["file"].get<std::string>();
                f.replace_extension("." + options.format);
                o = parseOutput(withOverrides(retarget(outs[i], f.string()), options), pointer, true);
            } else if (!options.dtype.empty() || !options.encoding.empty()) {
                o = parseOutput(withOverrides(outs[i], options), pointer, true);
            }
            outputs.push_back(o);
        }
        if (!options.onlyFile.empty() && outs.size() > 1)
            throw Error(option("file"), "the graph has " + std::to_string(outs.size()) + " outputs; use " + option("node", "NAME") +
                                            " with " + option("file") + ", or " + option("outdir"));
    }

    return outputs;
}

/// Compiles what the outputs name into cg's program: one root per node an
/// output reads, each output's channel map resolved to roots and components.
static void compileOutputs(const Graph& graph, const Registry& registry, const CompileOptions& options,
                    std::vector<OutputSpec>& outputs, CompiledGraph& out) {
    const json& doc = graph.doc();
    CompileShared shared;
    shared.graph = &graph;
    shared.registry = &registry;
    shared.options = options;
    shared.mappingList = &out.mappings;
    shared.inputFiles = &out.inputFiles;
    Compiler compiler(shared, *out.program);
    const json& nodes = doc.contains("nodes") ? doc["nodes"] : json::object();
    std::map<std::string, std::pair<size_t, Input>> roots;  // node name → its root: one root per node
    auto rootOf = [&](const std::string& name, const std::string& pointer) -> std::pair<size_t, Input> {
        if (auto r = roots.find(name); r != roots.end()) return r->second;
        Input in = compiler.texture(json(name), pointer);
        roots[name] = {out.program->rootCount(), in};
        out.program->addRoot(in);
        return roots[name];
    };
    auto isNode = [&](const std::string& name) { return nodes.contains(name); };
    auto noSuchNode = [&](const std::string& name, const std::string& pointer) {
        std::vector<std::string> names;
        for (auto it = nodes.begin(); it != nodes.end(); ++it) names.push_back(it.key());
        throw Error(pointer, "no node named \"" + name + "\"" + didYouMean(name, names));
    };
    for (OutputSpec& o : outputs) {
        if (o.kind == OutputSpec::Kind::Node) {
            if (!isNode(o.node)) noSuchNode(o.node, o.pointer + (o.pointer == option("node") ? "" : "/node"));
            auto [root, in] = rootOf(o.node, o.pointer + "/node");
            o.channels = in.channels;
            const json& node = nodes[o.node];
            if (node.is_object() && node.contains("type") && node["type"].is_string())
                if (const NodeType* t = registry.texture(node["type"].get<std::string>()); t && t->linearData && !o.encodingGiven)
                    o.srgb = false;
            const std::vector<std::string>& names = positionalNames(size_t(in.channels));
            o.channelMap.clear();
            for (int c = 0; c < in.channels; ++c)
                o.channelMap.push_back({names[size_t(c)], o.node, o.node, c, o.pointer, root, o.dtype});
            continue;
        }
        // Packed or layered: resolve each source to a node and a component.
        std::vector<OutputChannel> resolved;
        for (OutputChannel ch : o.channelMap) {
            int component = -1;
            if (!isNode(ch.node)) {
                const auto dot = ch.node.rfind('.');
                const std::string suffix = dot == std::string::npos ? "" : ch.node.substr(dot + 1);
                static const std::string rgb = "rgbRGB";
                if (dot == std::string::npos || suffix.size() != 1 || rgb.find(suffix[0]) == std::string::npos ||
                    !isNode(ch.node.substr(0, dot)))
                    noSuchNode(ch.node, ch.pointer);
                component = int(rgb.find(suffix[0]) % 3);
                ch.node = ch.node.substr(0, dot);
            }
            auto [root, in] = rootOf(ch.node, ch.pointer);
            ch.root = root;
            if (o.kind == OutputSpec::Kind::Channels) {
                if (component >= 0 && in.channels == 1)
                    throw Error(ch.pointer, "\"" + ch.node + "\" is a float node: it has no channel ." +
                                                std::string(1, "rgb"[component]) + " (name it alone)");
                if (component < 0 && in.channels == 3)
                    throw Error(ch.pointer, "\"" + ch.node + "\" is RGB: name one of its channels (" + ch.node + ".r, " +
                                                ch.node + ".g or " + ch.node + ".b)");
                ch.component = component < 0 ? 0 : component;
                resolved.push_back(ch);
            } else if (component >= 0 || in.channels == 1) {
                // A layer of one channel: LAYER.Y, OpenEXR's name for a lone channel.
                ch.component = component < 0 ? 0 : component;
                ch.name += ".Y";
                resolved.push_back(ch);
            } else {
                for (int c = 0; c < 3; ++c) {
                    OutputChannel one = ch;
                    one.component = c;
                    one.name += std::string(".") + "RGB"[c];
                    resolved.push_back(one);
                }
            }
        }
        if (int(resolved.size()) > io::kMaxFileChannels)
            throw Error(o.pointer + "/layers", "the layers hold " + std::to_string(resolved.size()) +
                                                   " channels, over " + std::to_string(io::kMaxFileChannels) + " a file may have");
        o.channelMap = std::move(resolved);
        o.channels = int(o.channelMap.size());
    }
    for (OutputSpec& o : outputs) {
        // A channel of a coverage node: never blended with the background (0
        // off the surface); beside colour channels, the file's alpha.
        const auto typeOf = [&](const std::string& n) {
            return nodes.contains(n) && nodes[n].is_object() ? nodes[n].value("type", json("")) : json("");
        };
        for (size_t c = 0; c < o.channelMap.size(); ++c)
            if (typeOf(o.channelMap[c].node) == "coverage") {
                o.channelMap[c].coverage = true;
                if (o.channelMap.size() > 1 && o.alpha < 0) o.alpha = int(c);
            }
        if (o.alpha >= 0) {
            const io::ImageFormat* f = io::formatForPath(o.file);
            o.unassociatedAlpha = f && std::string(f->name) == "PNG";  // PNG's alpha is unassociated; EXR's, TIFF's associated
        }
        if (o.write.mipmap && !o.wrapGiven) o.write.wrap = shared.tileable ? "periodic" : "clamp";
        o.write.colorSpace = o.srgb ? "sRGB" : "Linear";
        // A JPEG is sRGB colour to every reader, and OpenImageIO's writer tags
        // every one sRGB (Exif ColorSpace 1): linear values (a normal map,
        // packed data, "encoding": "linear") would be mislabelled, so they
        // are refused with where they can go.
        const io::ImageFormat* f = io::formatForPath(o.file);
        if (f && std::string(f->name) == "JPEG" && !o.srgb)
            throw Error(o.pointer + (o.encodingGiven ? "/encoding" : "/file"),
                        "JPEG files hold sRGB colour (every reader takes them so, and the writer tags them sRGB); " +
                            std::string(o.kind == OutputSpec::Kind::Node ? "this output is linear data" : "packed channels are linear data") +
                            ": write it as .png, .tif or .exr");
    }
    out.tileable = shared.tileable;
}

static std::unique_ptr<CompiledGraph> compileDocument(const Graph& graph, const CompileOptions& options) {
    const json& doc = graph.doc();
    checkKeys(doc, "", format::kTopLevelKeys, "the graph");
    if (!doc.contains("version")) throw Error("/version", "the graph needs \"version\": 1");
    if (doc["version"] != 1) throw Error("/version", "unsupported version " + doc["version"].dump() + " (this texbake reads version 1)");

    auto cg = std::make_unique<CompiledGraph>();
    parseScene(doc, *cg);
    if (doc.contains("nodes") && !doc["nodes"].is_object())
        throw Error("/nodes", "expected an object of named nodes, got " + describeJson(doc["nodes"]));
    const Registry& registry = builtinRegistry();
    checkAllNodes(graph, registry, options.limits);

    std::vector<OutputSpec> outputs = selectOutputs(doc, options);
    compileOutputs(graph, registry, options, outputs, *cg);
    cg->outputs = std::move(outputs);
    return cg;
}

}  // namespace texbake

namespace texbake {

std::string OutputSpec::sourceLabel() const {
    if (kind == Kind::Node) return node;
    // R=ao,G=rough,B=metal.g or height=h,normal=n: the names as the graph gives them.
    std::string s, last;
    for (const OutputChannel& c : channelMap) {
        const std::string name = kind == Kind::Layers ? c.name.substr(0, c.name.rfind('.')) : c.name;
        if (kind == Kind::Layers && name == last) continue;
        s += (s.empty() ? "" : ",") + name + "=" + c.source;
        last = name;
    }
    return s;
}

}  // namespace texbake

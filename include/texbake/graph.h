#pragma once
// Loading, overriding, validating and compiling texture graphs
// (docs/format.md). Errors are texbake::Error located by JSON Pointer.

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "texbake/image.h"
#include "texbake/limits.h"
#include "texbake/scene.h"

namespace texbake {

class Mapping;
class Program;  // the compiled nodes (internal)

/// An image held in memory rather than in a file (the Python module's numpy
/// arrays), read by image nodes whose "array" names it, filtered as a file's.
struct ArrayImage {
    int width = 0, height = 0, channels = 0;
    /// Values of 8-bit integers (v/255): decoded from sRGB unless the node's
    /// encoding says otherwise, as an 8-bit file; else linear by default.
    bool eightBit = false;
    /// Row-major from the top row, channels interleaved: as a file is read.
    std::vector<float> texels;
};

/// A parsed graph file: the JSON document and where it came from.
class Graph {
  public:
    /// Reads and parses `file`; syntax errors name file:line:column.
    /// `maxBytes`: Limits::graphBytes.
    static Graph load(const std::filesystem::path& file, long long maxBytes = Limits{}.graphBytes);
    /// Parses `text`; `name` labels error messages, `dir` resolves relative paths.
    static Graph parse(const std::string& text, const std::string& name,
                       const std::filesystem::path& dir);

    /// Applies `NODE.PARAM=JSON` (PARAM may be a dotted path into inline nodes,
    /// e.g. `checks.tex1.value=[1,0,0]`).
    void set(const std::string& assignment);
    /// The parts of `NODE.PARAM=JSON` that need no graph — the =, a dotted
    /// path of at least two names, a value that is JSON or a bare word —
    /// parsed, or Error: the command line checks them before any file is
    /// read (a malformed --set is exit 2). Returns the value.
    static nlohmann::json parseAssignment(const std::string& assignment, std::vector<std::string>& path);

    const nlohmann::json& doc() const { return doc_; }
    nlohmann::json& doc() { return doc_; }
    const std::string& name() const { return name_; }
    const std::filesystem::path& dir() const { return dir_; }
    /// The file's text as read (for provenance hashes).
    const std::string& text() const { return text_; }
    /// The --set assignments applied, in order.
    const std::vector<std::string>& overrides() const { return overrides_; }

    /// Attaches an in-memory image under `name` for image nodes' "array".
    void attachArray(const std::string& name, std::shared_ptr<const ArrayImage> image) { arrays_[name] = std::move(image); }
    /// The image attached under `name`, or null.
    std::shared_ptr<const ArrayImage> array(const std::string& name) const {
        auto it = arrays_.find(name);
        return it == arrays_.end() ? nullptr : it->second;
    }
    /// The names of the attached images, sorted.
    std::vector<std::string> arrayNames() const {
        std::vector<std::string> v;
        for (auto& [k, a] : arrays_) v.push_back(k);
        return v;
    }

  private:
    std::map<std::string, std::shared_ptr<const ArrayImage>> arrays_;
    std::string text_;
    std::vector<std::string> overrides_;
    nlohmann::json doc_;
    std::string name_;
    std::filesystem::path dir_;
};

/// One channel of an output file and where its values come from.
struct OutputChannel {
    std::string name;     ///< in the file: "Y", "R", "A", "normal.G"
    std::string node;     ///< the node it reads
    std::string source;   ///< as the graph names it: "ao", "albedo.g"
    int component = -1;   ///< which of the node's channels (−1: all, resolved by compile)
    std::string pointer;  ///< where the graph names it, for messages
    size_t root = 0;      ///< the program root holding `node` (set by compile)
    DType dtype = DType::UInt8;  ///< a layer's own dtype (other kinds: the output's)
    bool coverage = false;  ///< reads a coverage node: 0 off the surface, never blended with the background
};

struct OutputSpec {
    /// How the output names its values: one node; "channels" (1–4 channels
    /// packed by position); "layers" (named EXR layers).
    enum class Kind { Node, Channels, Layers };
    Kind kind = Kind::Node;
    std::string node;      ///< Kind::Node: the node's name, as in /nodes
    std::string file;      ///< as written in the graph (relative to its folder)
    std::string pointer;   ///< e.g. "/outputs/0"
    DType dtype = DType::UInt8;  ///< the file's (the widest of its channels')
    bool srgb = true;      ///< encode with the sRGB curve (integer files by default); never an "A" channel
    bool encodingGiven = false;  ///< the output (or --encoding) named its encoding
    int channels = 1;      ///< channels in the file
    /// Every channel of the file, in order (filled by compile for every kind).
    std::vector<OutputChannel> channelMap;
    /// The channel holding a coverage node among others (−1: none): the
    /// output is then on no background, its colour channels the surface's
    /// own, unassociated (PNG) or multiplied by the coverage (EXR, TIFF).
    int alpha = -1;
    bool unassociatedAlpha = false;
    /// The writer's settings: "compression" (PNG), the colour space the
    /// encoding implies, "mipmap" (.tx always) and its "wrap" ("periodic",
    /// "clamp", "black" or "mirror"; compile's default from the nodes).
    WriteOptions write;
    bool wrapGiven = false;
    /// "node", or for packed and layered outputs a description of the
    /// channels (e.g. R=ao,G=rough,B=metal) for provenance and names.
    std::string sourceLabel() const;
};

struct CompileOptions {
    /// Every antialiasing switched off, for `render --reference`.
    bool reference = false;
    /// Render only this node (`--node`); empty = the graph's outputs.
    std::string onlyNode;
    /// With onlyNode: the file to write (`-o`); may be empty. The graph's
    /// output of that node lends its dtype, encoding and compression where
    /// the file's format holds them.
    std::string onlyFile;
    /// `render --dtype` / `--encoding` ("srgb" or "linear"): for every
    /// output of the run; empty = as the graph says.
    std::string dtype, encoding;
    /// `render --format EXT`: every graph output written in that format (the
    /// file's extension replaced; its dtype and compression give way where
    /// the format lacks them, as for -o); empty = as the graph says.
    std::string format;
    /// The bounds the graph is held to (core/limits.h: nodes, depth,
    /// samples per pixel, image texels); the defaults unless a front end
    /// says otherwise (--limit, Python's set_limit).
    Limits limits;
};

/// A named or inline mapping reachable from the outputs, kept for `probe`.
struct NamedMapping {
    std::string pointer;
    std::shared_ptr<const Mapping> mapping;
};

struct CompiledGraph {
    CompiledGraph();
    ~CompiledGraph();
    CompiledGraph(const CompiledGraph&) = delete;
    CompiledGraph& operator=(const CompiledGraph&) = delete;

    Scene scene;
    float background[3] = {0, 0, 0};
    /// The nodes the outputs reach, one root per output, in order (internal:
    /// bake and probe run it).
    std::unique_ptr<Program> program;
    std::vector<OutputSpec> outputs;
    std::vector<NamedMapping> mappings;
    std::vector<std::string> inputFiles;  ///< image files the outputs read
    /// Some node the outputs reach has a non-zero `period`: MIP-mapped
    /// outputs then wrap periodically by default.
    bool tileable = false;
};

/// Validates the whole document and compiles what the outputs reach.
/// Throws Error naming the JSON Pointer of the first problem.
std::unique_ptr<CompiledGraph> compile(const Graph& graph, const CompileOptions& options = {});


}  // namespace texbake

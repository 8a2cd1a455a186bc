#pragma once
// The state of one `texbake serve`: the graph file, the overrides the page
// set, the latest previews, and the bake and watch threads (serve.cpp puts
// HTTP in front of it). Every public member locks; none throws but the
// constructor.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "serve/serve.h"
#include "texbake/graph.h"

namespace texbake::serve {

using json = nlohmann::ordered_json;

/// A file's modification time and size, to notice edits.
struct Stamp {
    long long mtime = -1, size = -1;
    bool operator!=(const Stamp& o) const { return mtime != o.mtime || size != o.size; }
};

class Session {
  public:
    explicit Session(const Options& o);
    ~Session();

    void start();
    void stop();

    /// GET /api/graph.
    json graphJson();

    /// POST /api/set: each "NODE.PARAM": value (null removes the override),
    /// checked by compiling the graph with them before any is kept.
    json set(const std::string& body, int& status);

    /// POST /api/save: the graph with its overrides written to its file.
    json save(int& status);

    /// GET /api/probe.
    json probe(const std::string& node, const std::string& x, const std::string& y, int& status);

    /// The PNG preview of output FILE (as the graph names it), if baked.
    bool preview(const std::string& file, std::string& png);

    /// The golden image of output FILE (--golden DIR/FILE, .png for other formats).
    bool golden(const std::string& file, std::string& png);

    /// GET /api/diff/FILE: the preview against the golden, as texbake diff --json.
    json diff(const std::string& file, int& status);

    /// Blocks until a bake newer than `seen` has been published (or `wait`
    /// passes, or the server stops); returns the latest event and its number.
    bool nextEvent(uint64_t& seen, std::string& data, std::chrono::milliseconds wait);
    uint64_t eventSeq();
    bool stopping();

  private:
    Graph withOverrides(const json& overrides) const;
    /// The session's compile options: its limits.
    CompileOptions compileOptions() const {
        CompileOptions co;
        co.limits = opt_.limits;
        return co;
    }
    Graph current();
    void checkPixels(const CompiledGraph& cg) const;

    /// Reads the graph file again (the watch, or the start): its text, the
    /// overrides applied again.
    void reload();
    std::string readLimitedFile();

    /// After any change (m_ held): the graph, its outputs, the files to
    /// watch, and a bake asked for. Errors are kept for the page.
    void refreshLocked();

    bool goldenPath(const std::string& file, std::filesystem::path& out) const;

    /// The graph with only its previewable outputs, each file renamed o<i>
    /// (unique once --format png replaces the extensions).
    Graph previewGraph(Graph g, std::vector<std::string>& files) const;

    void bakeLoop();

    void publishLocked(uint64_t gen, bool quick, std::map<std::string, std::string> pngs, double ms, const json& error);

    void watchLoop();

    Options opt_;
    std::mutex m_;
    std::condition_variable work_, events_;
    bool stopping_ = false;
    std::string text_;
    json overrides_ = json::object();
    Graph graph_;
    json doc_, error_, types_ = json::array();
    std::vector<json> outputs_;
    std::map<std::string, Stamp> inputs_;
    Stamp graphStamp_;
    std::atomic<uint64_t> wanted_{0};
    std::map<std::string, std::string> previews_;
    uint64_t eventSeq_ = 0;
    uint64_t fileVersion_ = 0;  ///< counts the graph file's readings: the page rebuilds its controls on a new one
    json lastEvent_ = json::object();
    std::filesystem::path temp_;
    std::atomic<uint64_t> diffs_{0};
    std::thread baker_, watcher_;
};


}  // namespace texbake::serve

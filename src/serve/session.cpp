// The serve session: overrides checked by compiling, previews baked on a
// thread of their own (a quick low-resolution pass, then the full one; a
// newer change stops a stale bake at its next tile), the graph file and the
// images it reads polled for edits.

#include "serve/session.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "cli/cli.h"
#include "core/atomic_files.h"
#include "core/limits.h"
#include "texbake/error.h"
#include "texbake/version.h"

namespace texbake::serve {

namespace {

using Clock = std::chrono::steady_clock;

/// Thrown from a bake's tile callback when a newer change has arrived.
struct Stale : std::exception {};

Stamp stampOf(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return {};
    return {(long long)st.st_mtim.tv_sec * 1000000000LL + st.st_mtim.tv_nsec, (long long)st.st_size};
}

std::string readFile(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

/// An error for the page, its run options as render's flags (the page
/// shows the command line: --set, not the library's "set").
json errorJson(const Error& e) {
    // The pointer alone (the graph's file name is the served one).
    std::string where = spellOptions(e.rawWhere(), cli::flagSpelling());
    const size_t at = where.find(": /");
    if (at != std::string::npos) where = where.substr(at + 2);
    return {{"error", cli::flagged(e)}, {"where", where}, {"message", spellOptions(e.rawMessage(), cli::flagSpelling())}};
}

/// A shell word, quoted where it needs it (for the command line the page shows).
std::string shellQuote(const std::string& s) {
    if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=:,") ==
                          std::string::npos)
        return s;
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

/// The graph file's text with `overrides` applied, its keys in the file's
/// order (what save writes and the page shows). The overrides were checked
/// by Graph::set, whose paths this follows: outputs.N.KEY, or NODE.PARAM with
/// PARAM a dotted path into inline nodes.
json orderedWithOverrides(const std::string& text, const json& overrides) {
    json doc = json::parse(text);
    for (auto it = overrides.begin(); it != overrides.end(); ++it) {
        std::vector<std::string> parts;
        std::string key = it.key();
        for (size_t at; (at = key.find('.')) != std::string::npos; key = key.substr(at + 1)) parts.push_back(key.substr(0, at));
        parts.push_back(key);
        json* target;
        size_t first;
        if (parts[0] == "outputs" && parts.size() == 3 && parts[1].find_first_not_of("0123456789") == std::string::npos) {
            target = &doc["outputs"][std::stoul(parts[1])];
            first = 2;
        } else {
            target = &doc["nodes"][parts[0]];
            first = 1;
        }
        for (size_t i = first; i + 1 < parts.size(); ++i) target = &(*target)[parts[i]];
        (*target)[parts.back()] = it.value();
    }
    return doc;
}

}  // namespace

Session::Session(const Options& o) : opt_(o) {
    if (o.graph == "-") throw Error("serve -", "serve needs a graph file (it watches and saves it), not standard input");
    reload();  // a graph that does not load is an error before the server starts
    temp_ = std::filesystem::temp_directory_path() /
            ("texbake-serve-" + std::to_string(::getpid()) + "-" + std::to_string(Clock::now().time_since_epoch().count()));
    std::filesystem::create_directories(temp_);
}

Session::~Session() {
    stop();
    std::error_code ec;
    std::filesystem::remove_all(temp_, ec);
}

void Session::start() {
    baker_ = std::thread([this] { bakeLoop(); });
    watcher_ = std::thread([this] { watchLoop(); });
}

void Session::stop() {
    {
        std::lock_guard<std::mutex> lock(m_);
        if (stopping_) return;
        stopping_ = true;
    }
    wanted_++;
    work_.notify_all();
    events_.notify_all();
    if (baker_.joinable()) baker_.join();
    if (watcher_.joinable()) watcher_.join();
}

json Session::graphJson() {
    std::lock_guard<std::mutex> lock(m_);
    json outs = json::array();
    for (auto& o : outputs_) outs.push_back(o);
    std::string command = "texbake render " + shellQuote(opt_.graph);
    if (!opt_.res.empty()) command += " --res " + opt_.res;
    for (auto it = overrides_.begin(); it != overrides_.end(); ++it)
        command += " --set " + shellQuote(it.key() + "=" + it.value().dump());
    json j = {{"file", opt_.graph}, {"graph", doc_}, {"overrides", overrides_}, {"outputs", outs},
              {"command", command}, {"generation", wanted_.load()}, {"file_version", fileVersion_},
              {"golden", !opt_.golden.empty()},
              {"version", version()}};
    if (!error_.is_null()) j["error"] = error_;
    if (eventSeq_ > 0) j["last_event"] = lastEvent_;  // the latest bake, as /api/events sent it
    j["types"] = types_;
    return j;
}

json Session::set(const std::string& body, int& status) {
    json edits;
    try {
        edits = json::parse(body);
    } catch (const json::exception&) {
        status = 400;
        return {{"error", "the body is not JSON"}, {"where", ""}};
    }
    if (!edits.is_object() || edits.empty()) {
        status = 400;
        return {{"error", "expected a JSON object of \"NODE.PARAM\": value"}, {"where", ""}};
    }
    std::lock_guard<std::mutex> lock(m_);
    json next = overrides_;
    for (auto it = edits.begin(); it != edits.end(); ++it) {
        if (it.value().is_null()) next.erase(it.key());
        else next[it.key()] = it.value();
    }
    try {
        Graph g = withOverrides(next);
        auto cg = compile(g, compileOptions());  // the limits apply to every override
        checkPixels(*cg);
    } catch (const Error& e) {
        status = 400;
        return errorJson(e);
    }
    overrides_ = next;
    refreshLocked();
    status = 200;
    return {{"ok", true}, {"generation", wanted_.load()}};
}

json Session::save(int& status) {
    std::lock_guard<std::mutex> lock(m_);
    const std::string text = doc_.dump(2) + "\n";
    try {
        writeFilesAtomic({opt_.graph}, [&](size_t, const std::filesystem::path& temp) {
            std::FILE* f = std::fopen(temp.c_str(), "wb");
            if (!f || std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fclose(f) != 0)
                throw Error(opt_.graph, "cannot write the graph");
        });
    } catch (const Error& e) {
        status = 500;
        return errorJson(e);
    }
    text_ = text;
    overrides_ = json::object();
    graphStamp_ = stampOf(opt_.graph);  // our own write is not an edit to re-read
    status = 200;
    return {{"ok", true}, {"file", opt_.graph}};
}

json Session::probe(const std::string& node, const std::string& x, const std::string& y, int& status) {
    Graph g = current();
    try {
        status = 200;
        return cli::probeJson(g, node, x + "," + y, "", opt_.res, opt_.limits);
    } catch (const Error& e) {
        status = 400;
        return errorJson(e);
    }
}

bool Session::preview(const std::string& file, std::string& png) {
    std::lock_guard<std::mutex> lock(m_);
    auto it = previews_.find(file);
    if (it == previews_.end()) return false;
    png = it->second;
    return true;
}

bool Session::golden(const std::string& file, std::string& png) {
    std::filesystem::path p;
    if (!goldenPath(file, p)) return false;
    png = readFile(p);
    return true;
}

json Session::diff(const std::string& file, int& status) {
    std::filesystem::path g;
    std::string png;
    if (!goldenPath(file, g) || !preview(file, png)) {
        status = 404;
        return {{"error", "no golden image or preview for " + file}, {"where", ""}};
    }
    const std::filesystem::path tmp = temp_ / ("diff-" + std::to_string(diffs_++) + ".png");
    {
        std::ofstream out(tmp, std::ios::binary);
        out << png;
    }
    try {
        json j = cli::diffJson(g.string(), tmp.string(), CompareThresholds{});
        std::filesystem::remove(tmp);
        status = 200;
        return j;
    } catch (const Error& e) {
        std::filesystem::remove(tmp);
        status = 400;
        return errorJson(e);
    }
}

bool Session::nextEvent(uint64_t& seen, std::string& data, std::chrono::milliseconds wait) {
    std::unique_lock<std::mutex> lock(m_);
    events_.wait_for(lock, wait, [&] { return stopping_ || eventSeq_ > seen; });
    if (stopping_) return false;
    if (eventSeq_ <= seen) {
        data.clear();  // a keep-alive
        return true;
    }
    seen = eventSeq_;
    data = lastEvent_.dump();
    return true;
}

uint64_t Session::eventSeq() {
    std::lock_guard<std::mutex> lock(m_);
    return eventSeq_;
}

bool Session::stopping() {
    std::lock_guard<std::mutex> lock(m_);
    return stopping_;
}

Graph Session::withOverrides(const json& overrides) const {
    Graph g = Graph::parse(text_, opt_.graph, std::filesystem::path(opt_.graph).parent_path());
    for (auto it = overrides.begin(); it != overrides.end(); ++it) g.set(it.key() + "=" + it.value().dump());
    return g;
}

Graph Session::current() {
    std::lock_guard<std::mutex> lock(m_);
    return graph_;
}

void Session::checkPixels(const CompiledGraph& cg) const {
    int w = cg.scene.width, h = cg.scene.height;
    if (!opt_.res.empty()) std::tie(w, h) = cli::sizeOf(opt_.res).pair();
    if (double(w) * h > double(1LL << 28))
        throw Error("/resolution", std::to_string(w) + "x" + std::to_string(h) + " is over the limit of 268435456 pixels");
}

void Session::reload() {
    const std::string text = readLimitedFile();
    std::lock_guard<std::mutex> lock(m_);
    text_ = text;
    graphStamp_ = stampOf(opt_.graph);
    ++fileVersion_;
    refreshLocked();
}

std::string Session::readLimitedFile() {
    std::ifstream in(opt_.graph, std::ios::binary);
    if (!in) throw Error(opt_.graph, "cannot open the graph file");
    return readLimited(in, opt_.graph, "graph", opt_.limits.graphBytes);
}

void Session::refreshLocked() {
    error_ = nullptr;
    try {
        graph_ = withOverrides(overrides_);
        doc_ = orderedWithOverrides(text_, overrides_);
        auto cg = compile(graph_, compileOptions());
        outputs_.clear();
        for (size_t i = 0; i < cg->outputs.size(); ++i) {
            const OutputSpec& o = cg->outputs[i];
            json j = {{"file", o.file}, {"pointer", o.pointer}, {"preview", o.kind != OutputSpec::Kind::Layers},
                      {"kind", o.kind == OutputSpec::Kind::Node ? "node" : o.kind == OutputSpec::Kind::Channels ? "channels" : "layers"}};
            if (o.kind == OutputSpec::Kind::Node) j["node"] = o.node;
            std::filesystem::path g;
            j["golden"] = goldenPath(o.file, g);
            outputs_.push_back(j);
        }
        inputs_.clear();
        for (auto& f : cg->inputFiles) inputs_[f] = stampOf(f);
        json used = json::array();
        std::set<std::string> names;  // every node's type, inline ones included
        std::function<void(const json&)> collect = [&](const json& n) {
            if (!n.is_object()) return;
            if (n.contains("type") && n["type"].is_string()) {
                std::string t = n["type"].get<std::string>();
                if (t == "mapping" && n.contains("kind") && n["kind"].is_string()) t = n["kind"].get<std::string>();
                names.insert(t);
            }
            for (auto& v : n) collect(v);
        };
        if (doc_.contains("nodes")) collect(doc_["nodes"]);
        for (auto& t : cli::nodesJson())
            if (names.count(t["name"].get<std::string>())) used.push_back(json::parse(t.dump()));
        types_ = used;
    } catch (const Error& e) {
        error_ = errorJson(e);
        try {
            doc_ = json::parse(text_);
        } catch (...) {
        }
    }
    wanted_++;
    work_.notify_all();
}

bool Session::goldenPath(const std::string& file, std::filesystem::path& out) const {
    if (opt_.golden.empty()) return false;
    std::filesystem::path f(file);
    if (f.extension() != ".png") f.replace_extension(".png");
    out = std::filesystem::path(opt_.golden) / f;
    std::error_code ec;
    return std::filesystem::is_regular_file(out, ec);
}

Graph Session::previewGraph(Graph g, std::vector<std::string>& files) const {
    nlohmann::json& outs = g.doc()["outputs"];
    nlohmann::json kept = nlohmann::json::array();
    for (size_t i = 0; i < outs.size(); ++i) {
        if (outs[i].contains("layers")) continue;
        const std::string file = outs[i]["file"].get<std::string>();
        files.push_back(file);
        nlohmann::json o = outs[i];
        o["file"] = "o" + std::to_string(i) + std::filesystem::path(file).extension().string();
        o.erase("mipmap");
        kept.push_back(o);
    }
    outs = kept;
    return g;
}

void Session::bakeLoop() {
    uint64_t done = 0;
    for (;;) {
        Graph g;
        uint64_t gen;
        {
            std::unique_lock<std::mutex> lock(m_);
            work_.wait(lock, [&] { return stopping_ || wanted_ > done; });
            if (stopping_) return;
            gen = wanted_;
            if (!error_.is_null()) {  // nothing to bake: the page shows the error
                done = gen;
                publishLocked(gen, false, {}, 0, error_);
                continue;
            }
            g = graph_;
        }
        try {
            std::vector<std::string> files;
            Graph pg = previewGraph(g, files);
            auto cg = compile(g, compileOptions());
            int w = cg->scene.width, h = cg->scene.height;
            if (!opt_.res.empty()) std::tie(w, h) = cli::sizeOf(opt_.res).pair();
            const bool quick = double(w) * h > 160.0 * 160.0;
            for (int pass = quick ? 0 : 1; pass < 2; ++pass) {
                const auto t0 = Clock::now();
                cli::RenderRequest r;
                r.limits = opt_.limits;
                r.format = "png";
                r.outdir = (temp_ / ("bake-" + std::to_string(gen) + "-" + std::to_string(pass))).string();
                if (pass == 0) r.res = std::to_string(std::max(1, w / 4)) + "x" + std::to_string(std::max(1, h / 4));
                else if (!opt_.res.empty()) r.res = opt_.res;
                r.onTile = [this, gen](size_t, size_t) {
                    if (wanted_ != gen) throw Stale();
                };
                std::map<std::string, std::string> pngs;
                if (!files.empty()) {
                    auto paths = cli::renderFiles(pg, r);
                    for (size_t i = 0; i < paths.size(); ++i) pngs[files[i]] = readFile(paths[i]);
                }
                std::filesystem::remove_all(r.outdir);
                const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
                std::lock_guard<std::mutex> lock(m_);
                if (wanted_ != gen) throw Stale();
                publishLocked(gen, pass == 0, std::move(pngs), ms, nullptr);
            }
            done = gen;
        } catch (const Stale&) {
            // a newer change: bake that instead
        } catch (const Error& e) {
            std::lock_guard<std::mutex> lock(m_);
            done = gen;
            publishLocked(gen, false, {}, 0, errorJson(e));
        }
        std::error_code ec;
        for (auto& d : std::filesystem::directory_iterator(temp_, ec))
            if (d.path().filename().string().rfind("bake-", 0) == 0) std::filesystem::remove_all(d.path(), ec);
    }
}

void Session::publishLocked(uint64_t gen, bool quick, std::map<std::string, std::string> pngs, double ms, const json& error) {
    if (error.is_null())
        for (auto& [file, png] : pngs) previews_[file] = std::move(png);
    ++eventSeq_;
    lastEvent_ = {{"event", eventSeq_}, {"generation", gen}, {"file_version", fileVersion_}, {"quick", quick}, {"ms", ms}};
    if (!error.is_null()) lastEvent_["error"] = error;
    events_.notify_all();
}

void Session::watchLoop() {
    for (;;) {
        {
            std::unique_lock<std::mutex> lock(m_);
            if (work_.wait_for(lock, std::chrono::milliseconds(200), [&] { return stopping_; })) return;
            bool changed = stampOf(opt_.graph) != graphStamp_;
            for (auto& [f, s] : inputs_) changed = changed || stampOf(f) != s;
            if (!changed) continue;
        }
        try {
            reload();
        } catch (const Error& e) {
            std::lock_guard<std::mutex> lock(m_);
            graphStamp_ = stampOf(opt_.graph);
            ++fileVersion_;
            error_ = errorJson(e);
            wanted_++;
            work_.notify_all();
        }
    }
}

}  // namespace texbake::serve

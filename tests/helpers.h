#pragma once
// Shared helpers: compile graphs from text, bake them in-process as float,
// run the real executable, compare images.

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "doctest/doctest.h"
#include "texbake/bake.h"
#include "texbake/graph.h"

namespace testing {

inline texbake::Graph graphFromText(const std::string& text) {
    return texbake::Graph::parse(text, "test.json", std::filesystem::temp_directory_path());
}

/// Bakes the graph's first output as float values (linear), in-process.
inline std::vector<float> bakeFloat(const std::string& text, bool reference = false, int spp = 64, int threads = 0,
                                    int* channels = nullptr, int tile = 64) {
    texbake::Graph g = graphFromText(text);
    texbake::CompileOptions co;
    co.reference = reference;
    auto cg = texbake::compile(g, co);
    for (auto& o : cg->outputs) {
        o.dtype = texbake::DType::Float;
        o.srgb = false;
    }
    texbake::BakeOptions bo;
    bo.reference = reference;
    bo.spp = spp;
    bo.threads = threads;
    bo.tileSize = tile;
    auto images = texbake::bake(*cg, bo);
    std::vector<float> v(images[0].bytes.size() / 4);
    for (size_t i = 0; i < v.size(); ++i) v[i] = images[0].valueAsFloat(i);
    if (channels) *channels = images[0].channels;
    return v;
}

inline double rmse(const std::vector<float>& a, const std::vector<float>& b) {
    double s = 0;
    for (size_t i = 0; i < a.size(); ++i) s += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
    return std::sqrt(s / double(a.size()));
}

struct RunResult {
    int status;
    std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// Runs the real executable, `texbake ARGS`, through the shell (stdin from
/// /dev/null); captures stdout, stderr, status. Each start costs ~0.4 s with
/// Debian's OpenImageIO (the loader binds ~260 shared libraries), so the
/// suite keeps these to what only a process shows: exit codes as the shell
/// sees them, signals, stdin, "nothing written" from outside.
inline RunResult runExecutable(const std::string& args) {
    static int counter = 0;
    auto dir = std::filesystem::temp_directory_path();
    std::string tag = std::to_string(::getpid()) + "_" + std::to_string(counter++);
    auto o = dir / ("tb_out_" + tag), e = dir / ("tb_err_" + tag);
    std::string cmd = std::string(TEXBAKE_EXE) + " " + args + " >" + o.string() + " 2>" + e.string() + " </dev/null";
    int rc = std::system(cmd.c_str());
    RunResult r{WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(o), slurp(e)};
    std::filesystem::remove(o);
    std::filesystem::remove(e);
    return r;
}

/// Runs `texbake ARGS` in this process, through the entry point the
/// executable calls (texbake::cli::main), with stdout and stderr captured at
/// the file descriptors. Arguments are split at spaces (no quoting). No
/// process start-up (~0.4 s with Debian's OpenImageIO), so a corpus of bad
/// inputs costs milliseconds; exit codes and "nothing written" are also
/// checked through the real executable by a few runTexbake cases.
RunResult runInProcess(const std::string& args);

/// `texbake ARGS` as most tests want it: in-process (the executable's own
/// entry point; the test "the executable gives the same message, status and
/// no file as the in-process entry point" holds the two equal).
inline RunResult runTexbake(const std::string& args) { return runInProcess(args); }

/// A fresh empty folder under the temp directory.
inline std::filesystem::path scratchDir(const std::string& name) {
    auto d = std::filesystem::temp_directory_path() / ("texbake_test_" + name + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}

inline void writeFile(const std::filesystem::path& p, const std::string& text) {
    std::ofstream(p, std::ios::binary) << text;
}

inline std::string sourcePath(const std::string& rel) { return std::string(TEXBAKE_SOURCE_DIR) + "/" + rel; }

/// Whether two writers of one image give the same bytes: `mine` and
/// `theirs` each write DIR/NAME.mine / .theirs (keeping NAME's extension),
/// with SOURCE_DATE_EPOCH unset and then set (1700000000, a date the files
/// then record), which is left unset afterwards. Returns how many pairs
/// were compared; each pair is one CHECK.
template <class Mine, class Theirs>
int sameBytesWithAndWithoutDate(const std::filesystem::path& dir, const std::string& ext, Mine mine, Theirs theirs) {
    int compared = 0;
    for (const char* epoch : {"", "1700000000"}) {
        if (*epoch) setenv("SOURCE_DATE_EPOCH", epoch, 1);
        else unsetenv("SOURCE_DATE_EPOCH");
        const std::filesystem::path a = dir / ("mine" + ext), b = dir / ("theirs" + ext);
        mine(a);
        theirs(b);
        CAPTURE(epoch);
        CHECK(slurp(a) == slurp(b));
        ++compared;
    }
    unsetenv("SOURCE_DATE_EPOCH");
    return compared;
}

/// The receding-plane checkerboard at a small size, with the given aamode.
inline std::string recedingPlane(const std::string& aamode, int w = 160, int h = 120, int strata = 4) {
    return R"({"version": 1, "resolution": [)" + std::to_string(w) + ", " + std::to_string(h) + R"(],
      "camera": {"type": "perspective", "eye": [0, 0, 1], "look_at": [0, 8, 0.3], "up": [0, 0, 1], "fov": 50},
      "background": 0.5,
      "nodes": {"c": {"type": "checkerboard", "aamode": ")" + aamode + R"(", "strata": )" + std::to_string(strata) + R"(}},
      "outputs": [{"node": "c", "file": "c.exr", "dtype": "float"}]})";
}

}  // namespace testing

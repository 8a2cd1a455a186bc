#pragma once
// Timing helpers shared by the benchmark programs: medians of repeated runs.

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <system_error>
#include <vector>

#include "texbake/bake.h"
#include "texbake/graph.h"

namespace texbake::bench {

/// One option of a benchmark program's command line: --name VALUE, the
/// value handed to `set`, which returns false when it is not one.
struct Option {
    const char* name;
    const char* what;  ///< e.g. "a positive integer"
    std::function<bool(const char*)> set;
};

/// A whole positive int (no sign, no trailing characters, no overflow).
inline bool parsePositive(const char* s, int& out) {
    int v = 0;
    const char* end = s + std::strlen(s);
    auto [p, ec] = std::from_chars(s, end, v);
    if (ec != std::errc() || p != end || v <= 0) return false;
    out = v;
    return true;
}
inline Option positiveOption(const char* name, int& value) {
    return {name, "a positive integer", [&value](const char* s) { return parsePositive(s, value); }};
}

/// Reads argv: the options, and where `positional` is given one argument
/// that is not an option. --help or -h prints `usage` and exits 0; anything
/// else it does not know, or an option without its value, is one line on
/// stderr and exit status 2.
inline void parseCommandLine(int argc, char** argv, const char* usage, const std::vector<Option>& options,
                             std::string* positional = nullptr) {
    auto fail = [&](const std::string& msg) {
        std::fprintf(stderr, "%s: %s (see --help)\n", argv[0], msg.c_str());
        std::exit(2);
    };
    bool havePositional = false;
    for (int i = 1; i < argc; ++i) {
        const char* a = argv[i];
        if (!std::strcmp(a, "--help") || !std::strcmp(a, "-h")) {
            std::printf("usage: %s %s\n", argv[0], usage);
            std::exit(0);
        }
        const Option* o = nullptr;
        for (const Option& c : options)
            if (!std::strcmp(a, c.name)) o = &c;
        if (o) {
            if (i + 1 >= argc) fail(std::string(a) + " needs a value: " + o->what);
            if (!o->set(argv[++i])) fail(std::string(a) + " " + argv[i] + ": not " + o->what);
        } else if (a[0] == '-' || !positional || havePositional) {
            fail(std::string("unknown argument ") + a);
        } else {
            *positional = a;
            havePositional = true;
        }
    }
}

inline double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

/// Median wall-clock seconds of `runs` calls of f.
inline double timeIt(int runs, const std::function<void()>& f) {
    std::vector<double> t;
    for (int r = 0; r < runs; ++r) {
        auto a = std::chrono::steady_clock::now();
        f();
        t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
    }
    return median(t);
}

/// Keeps results alive so the compiler cannot drop the work.
inline volatile float benchSink;

/// Seconds of one bake's evaluation (encode included, no file write).
inline double bakeSeconds(const CompiledGraph& cg, int threads) {
    BakeOptions bo;
    bo.threads = threads;
    BakeStats st;
    auto images = bake(cg, bo, &st);
    benchSink = images[0].valueAsFloat(images[0].bytes.size() / images[0].bytesPerValue() / 2);
    return st.evalSeconds;
}

/// Medians of one-thread and T-thread bakes, the runs interleaved so that
/// the machine's drift (it is shared and noisy) falls on both alike.
inline void bakeMedians(const CompiledGraph& cg, int threads, int runs, double& t1, double& tN) {
    std::vector<double> a, b;
    for (int r = 0; r < runs; ++r) {
        a.push_back(bakeSeconds(cg, 1));
        b.push_back(bakeSeconds(cg, threads));
    }
    t1 = median(a);
    tN = median(b);
}

}  // namespace texbake::bench

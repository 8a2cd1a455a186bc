#pragma once
// Timing helpers shared by the benchmark programs: medians of repeated runs.

#include <algorithm>
#include <chrono>
#include <functional>
#include <vector>

#include "texbake/bake.h"
#include "texbake/graph.h"

namespace texbake::bench {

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

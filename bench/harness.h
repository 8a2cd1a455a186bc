#pragma once
// Timing helpers shared by the benchmark programs: medians of repeated runs.

#include <algorithm>
#include <chrono>
#include <functional>
#include <vector>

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

}  // namespace texbake::bench

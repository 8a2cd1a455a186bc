#pragma once
// render's reports (cli/render_report.cpp): the progress bar, the warning
// for values an integer file clipped, and --stats as text or JSON.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include "core/clock.h"
#include "texbake/bake.h"

namespace texbake::cli {

/// The process's peak resident memory so far.
double peakMemoryMB();

/// Draws "[=====     ]  45%  2.3 s left" on stderr, at most every 0.1 s, once
/// the bake has run for a second; any thread may call it.
class ProgressBar {
  public:
    explicit ProgressBar(bool enabled) : enabled_(enabled), start_(Clock::now()) {}
    ~ProgressBar() {
        if (drawn_) std::fprintf(stderr, "\r%60s\r", "");
    }
    void update(size_t done, size_t total) {
        if (!enabled_ || !mutex_.try_lock()) return;
        auto now = Clock::now();
        double elapsed = secondsBetween(start_, now);
        if (elapsed > 1.0 && secondsBetween(last_, now) > 0.1 && total > 0) {
            double f = double(done) / double(total);
            int bars = int(f * 30);
            double left = f > 0 ? elapsed * (1 - f) / f : 0;
            std::fprintf(stderr, "\r[%.*s%*s] %3d%%  %.1f s left ", bars, "==============================", 30 - bars,
                         "", int(f * 100), left);
            std::fflush(stderr);
            last_ = now;
            drawn_ = true;
        }
        mutex_.unlock();
    }

  private:
    bool enabled_, drawn_ = false;
    Clock::time_point start_, last_;
    std::mutex mutex_;
};

/// What --stats reports beside the bake's own statistics.
struct StatsReport {
    std::string graph;
    bool json = false;
    int variant = -1;  ///< the --variants line's index, or -1
    double loadSeconds = 0, writeSeconds = 0;
};

/// Integer files hold [0, 1]: says on stderr what each clipped, instead of
/// losing it silently.
void warnClipped(const BakeStats& stats, const std::vector<BakedImage>& images,
                 const std::vector<std::filesystem::path>& paths);

/// --stats on stdout; the float outputs' ranges are measured here (outside
/// the timed bake) into `stats`.
void printStats(const StatsReport& r, BakeStats& stats, const std::vector<BakedImage>& images,
                const std::vector<std::filesystem::path>& paths);

}  // namespace texbake::cli

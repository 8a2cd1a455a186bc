#pragma once
// The clock texbake times with (--stats, bench, serve) and the seconds
// between two of its readings.

#include <chrono>

namespace texbake {

using Clock = std::chrono::steady_clock;

inline double secondsBetween(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
}

}  // namespace texbake

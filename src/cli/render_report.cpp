// render's reports: the progress bar, the clipping warning, and --stats
// (text or --json): times, threads, samples, each node's and the encode's
// thread-seconds, the octaves the footprint clamp left, memory, the ranges.

#include "cli/render_report.h"

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <mutex>

#include "core/isa.h"
#include "io/formats.h"
#include "texbake/version.h"

namespace texbake::cli {

namespace {

/// Each per-ISA family's build, for --stats --json.
nlohmann::ordered_json isaFamiliesJson() {
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    for (const auto& [family, build] : isa::familyBuilds()) j[family] = build;
    return j;
}

/// What an integer file clipped of its values (below 0, above 1, not finite).
uint64_t clippedOf(const ValueRange& r) { return r.below + r.above + r.nonFinite; }

}  // namespace

double peakMemoryMB() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_maxrss / 1024.0;  // Linux reports kilobytes
}



void warnClipped(const BakeStats& stats, const std::vector<BakedImage>& images,
                 const std::vector<std::filesystem::path>& paths) {
    for (size_t i = 0; i < images.size(); ++i) {
        if (!io::isInteger(images[i].dtype) || clippedOf(stats.ranges[i]) == 0) continue;
        const ValueRange& r = stats.ranges[i];
        std::fprintf(stderr,
                     "texbake: warning: %s: %.3g%% of the values were clipped to [0, 1] (they range from %.4g to %.4g%s); "
                     "map it into [0, 1] with a remap node (\"in\": [lo, hi]) or write a float format (.exr)\n",
                     paths[i].string().c_str(), 100.0 * double(clippedOf(stats.ranges[i])) / double(std::max<uint64_t>(1, r.values)),
                     r.lo, r.hi, r.nonFinite ? ", and some are not finite" : "");
    }
}

void printStats(const StatsReport& r, BakeStats& stats, const std::vector<BakedImage>& images,
                const std::vector<std::filesystem::path>& paths) {
    for (size_t i = 0; i < images.size(); ++i)  // outside the timed bake
        if (!io::isInteger(images[i].dtype)) stats.ranges[i] = rangeOf(images[i]);
    nlohmann::ordered_json ranges = nlohmann::ordered_json::array();
    for (size_t i = 0; i < images.size(); ++i) {
        const ValueRange& r = stats.ranges[i];
        ranges.push_back({{"file", paths[i].string()}, {"min", r.lo}, {"max", r.hi},
                          {"clipped_fraction", io::isInteger(images[i].dtype)
                                                   ? double(clippedOf(stats.ranges[i])) / double(std::max<uint64_t>(1, r.values))
                                                   : 0.0}});
    }
    nlohmann::ordered_json nodesJson = nlohmann::ordered_json::object();
    for (const auto& [node, secs] : stats.nodeSeconds) nodesJson[node] = secs;
    if (r.json) {
        nlohmann::ordered_json j = {{"graph", r.graph},
                                    {"isa", isaName()},
                                    {"isa_families", isaFamiliesJson()},
                                    {"load_s", r.loadSeconds},
                                    {"evaluate_s", stats.evalSeconds},
                                    {"encode_thread_s", stats.encodeSeconds},
                                    {"geometry_thread_s", stats.geometrySeconds},
                                    {"nodes_thread_s", nodesJson},
                                    {"write_s", r.writeSeconds},
                                    {"threads", stats.threads},
                                    {"samples", stats.samples},
                                    {"samples_per_s", stats.samples / std::max(stats.evalSeconds, 1e-9)},
                                    {"peak_memory_mb", peakMemoryMB()}};
        if (r.variant >= 0) j["variant"] = r.variant;
        std::vector<std::string> files;
        for (auto& p : paths) files.push_back(p.string());
        j["outputs"] = files;
        j["ranges"] = ranges;  // per output: the values before storing (linear), and what an integer file clipped
        nlohmann::ordered_json oct = nlohmann::ordered_json::object();
        for (const auto& o : stats.octaves)
            oct[o.node] = {{"asked", o.asked}, {"min", o.min}, {"mean", o.mean}, {"max", o.max}};
        j["octaves"] = oct;  // per noise node: octaves asked and evaluated after the footprint clamp
        std::printf("%s\n", j.dump().c_str());
        return;
    }
    std::printf("isa       %s\n", isaName());
    std::printf("load      %9.3f s\n", r.loadSeconds);
    std::printf("evaluate  %9.3f s  (%d threads, %llu samples, %.3g samples/s, %.2f ns/sample/thread)\n",
                stats.evalSeconds, stats.threads, (unsigned long long)stats.samples,
                stats.samples / std::max(stats.evalSeconds, 1e-9),
                stats.evalSeconds * stats.threads * 1e9 / std::max<double>(1, stats.samples));
    std::printf("  geometry %8.3f s  (thread-seconds: sample positions, rays, hits, differentials)\n",
                stats.geometrySeconds);
    for (const auto& [node, secs] : stats.nodeSeconds)
        std::printf("  node    %9.3f s  %s\n", secs, node.c_str());
    std::printf("  encode  %9.3f s  (thread-seconds converting to the output dtype, inside evaluate)\n",
                stats.encodeSeconds);
    for (const auto& o : stats.octaves)
        std::printf("  octaves %s: %d asked, %.3g evaluated on average (%.3g to %.3g; the footprint clamp)\n",
                    o.node.c_str(), o.asked, o.mean, o.min, o.max);
    std::printf("write     %9.3f s\n", r.writeSeconds);
    std::printf("memory    %9.1f MB peak\n", peakMemoryMB());
    for (size_t i = 0; i < paths.size(); ++i)
        std::printf("wrote     %s  (values %.4g … %.4g)\n", paths[i].string().c_str(), stats.ranges[i].lo,
                    stats.ranges[i].hi);
}

}  // namespace texbake::cli

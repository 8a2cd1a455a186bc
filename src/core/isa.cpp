#include "core/isa.h"

#include <algorithm>
#include <cstdlib>
#include <vector>

#include "core/isa_family.h"
#include "texbake/error.h"
#include "texbake/version.h"

#if defined(__x86_64__)
#include <cpuid.h>
#endif

namespace texbake::isa {

namespace {

struct Named {
    const char* name;
    Level level;
};

#if defined(__x86_64__)
// The psABI names, then the old ones as aliases.
constexpr Named kNames[] = {{"x86-64", Level::Baseline},  {"x86-64-v2", Level::V2}, {"x86-64-v3", Level::V3},
                            {"x86-64-v4", Level::V4},     {"avx512vbmi", Level::V4Vbmi}, {"sse2", Level::Baseline},
                            {"avx2", Level::V3},          {"avx512", Level::V4Vbmi}};
constexpr int kLevelNames = 5;

/// The features each level adds to the one below, as GCC and clang's
/// __builtin_cpu_supports name them.
std::vector<const char*> featuresOf(Level level) {
    switch (level) {
    case Level::Baseline: return {};
    case Level::V2: return {"sse3", "ssse3", "sse4.1", "sse4.2", "popcnt"};
    case Level::V3: return {"avx", "avx2", "bmi", "bmi2", "f16c", "fma", "lzcnt", "movbe"};
    case Level::V4: return {"avx512f", "avx512bw", "avx512cd", "avx512dq", "avx512vl"};
    case Level::V4Vbmi: return {"avx512vbmi"};
    }
    return {};
}

/// CPUID leaf `leaf`'s ECX bit `bit` (for the features clang 14's
/// __builtin_cpu_supports does not name).
bool cpuidEcx(unsigned leaf, int bit) {
    unsigned a, b, c, d;
    return __get_cpuid(leaf, &a, &b, &c, &d) && (c >> bit & 1);
}

bool has(const char* feature) {
    __builtin_cpu_init();
    const std::string f = feature;
    if (f == "f16c") return cpuidEcx(1, 29) && __builtin_cpu_supports("avx");  // needs the AVX state
    if (f == "movbe") return cpuidEcx(1, 22);
    if (f == "lzcnt") return cpuidEcx(0x80000001u, 5);  // ABM
    // __builtin_cpu_supports takes a string literal only (and checks that the
    // OS saves the AVX and AVX-512 registers): one case each.
#define TEXBAKE_FEATURE(name) \
    if (f == name) return __builtin_cpu_supports(name);
    TEXBAKE_FEATURE("sse3") TEXBAKE_FEATURE("ssse3") TEXBAKE_FEATURE("sse4.1") TEXBAKE_FEATURE("sse4.2")
    TEXBAKE_FEATURE("popcnt") TEXBAKE_FEATURE("avx") TEXBAKE_FEATURE("avx2") TEXBAKE_FEATURE("bmi")
    TEXBAKE_FEATURE("bmi2") TEXBAKE_FEATURE("fma") TEXBAKE_FEATURE("avx512f") TEXBAKE_FEATURE("avx512bw")
    TEXBAKE_FEATURE("avx512cd") TEXBAKE_FEATURE("avx512dq") TEXBAKE_FEATURE("avx512vl") TEXBAKE_FEATURE("avx512vbmi")
#undef TEXBAKE_FEATURE
    return false;
}

/// The features of `level` and those below it this CPU lacks.
std::vector<const char*> missing(Level level) {
    std::vector<const char*> out;
    for (int l = 1; l <= int(level); ++l)
        for (const char* f : featuresOf(Level(l)))
            if (!has(f)) out.push_back(f);
    return out;
}
#else
constexpr Named kNames[] = {{"neon", Level::Baseline}, {"aarch64", Level::Baseline}};
constexpr int kLevelNames = 1;
std::vector<const char*> missing(Level level) {
    return level == Level::Baseline ? std::vector<const char*>{} : std::vector<const char*>{"an x86-64 CPU"};
}
#endif

std::string choices() {
    std::string s;
    for (int i = 0; i < kLevelNames; ++i) s += (i ? ", " : "") + std::string(kNames[i].name);
    return s;
}

}  // namespace

const char* name(Level level) {
    for (const Named& n : kNames)
        if (n.level == level) return n.name;
    return "?";
}

Level cpu() {
    static const Level best = [] {
        Level l = Level::Baseline;
        for (int k = 1; k < kLevelNames; ++k)
            if (missing(Level(k)).empty()) l = Level(k);
        return l;
    }();
    return best;
}

Level parse(const std::string& text) {
    const std::string where = "TEXBAKE_ISA=" + text;
    for (const Named& n : kNames) {
        if (text != n.name) continue;
        const std::vector<const char*> lack = missing(n.level);
        if (!lack.empty()) {
            std::string list;
            for (size_t i = 0; i < lack.size(); ++i) list += (i ? ", " : "") + std::string(lack[i]);
            throw Error(where, std::string(name(n.level)) + " needs " + list + ", which this CPU lacks (it has " +
                                   name(cpu()) + ")");
        }
        return n.level;
    }
    throw Error(where, "unknown instruction set (choices: " + choices() + ")");
}

Level chosen() {
    static const Level level = [] {
        const char* forced = std::getenv("TEXBAKE_ISA");
        return forced && *forced ? parse(forced) : cpu();
    }();
    return level;
}

std::vector<std::pair<const char*, const char* (*)()>>& families() {
    static std::vector<std::pair<const char*, const char* (*)()>> list;
    return list;
}

std::vector<std::pair<std::string, std::string>> familyBuilds() {
    std::vector<std::pair<std::string, std::string>> out;
    for (const auto& [family, build] : families()) out.emplace_back(family, build());
    std::sort(out.begin(), out.end());
    return out;
}

std::string report() {
    std::string s = std::string("level ") + name(chosen()) + " (this CPU: " + name(cpu()) +
                    "; TEXBAKE_ISA=" + choices() + " forces one)\n";
    for (const auto& [family, build] : familyBuilds()) {
        s += "  " + family + std::string(family.size() < 10 ? 10 - family.size() : 1, ' ') + build + "\n";
    }
    return s;
}

}  // namespace texbake::isa

namespace texbake {
const char* isaName() { return isa::name(isa::chosen()); }
}  // namespace texbake

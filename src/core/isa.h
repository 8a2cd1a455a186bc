#pragma once
// Instruction sets: the levels a CPU can have, which one this process uses
// (the CPU's best, or TEXBAKE_ISA), and the builds of the per-ISA loops each
// level can run. Every build of a loop computes the same bits (no FMA
// contraction, no fast-math), so the choice changes only the time.
//
// x86-64: the psABI levels (x86-64 = SSE2, x86-64-v2, x86-64-v3 = AVX2, FMA,
// BMI2, x86-64-v4 = AVX-512 F/BW/DQ/VL) and avx512vbmi (v4 and VBMI, which
// the noise kernels' byte lookups use). aarch64: one level, neon (the
// baseline; the loops are the compiler-vectorised generic code).

#include <array>
#include <string>
#include <utility>
#include <vector>

namespace texbake::isa {

enum class Level : int { Baseline = 0, V2 = 1, V3 = 2, V4 = 3, V4Vbmi = 4 };

/// The level's name: "x86-64", "x86-64-v2", "x86-64-v3", "x86-64-v4",
/// "avx512vbmi"; "neon" on aarch64.
const char* name(Level level);

/// The best level this CPU has.
Level cpu();

/// TEXBAKE_ISA's level if set (checked: a name this build knows, at most the
/// CPU's; else an Error naming what is missing), else cpu(). Decided once.
Level chosen();

/// The level TEXBAKE_ISA=text asks for, checked against this CPU.
Level parse(const std::string& text);

/// The builds a per-ISA loop family can have, in order; a family has the
/// Base build always and others where it pays. Each needs a level.
enum class Build : int { Base = 0, Avx2 = 1, Avx512 = 2, Avx512Vbmi = 3 };
inline constexpr int kBuilds = 4;

/// The build's name as the loops' tables carry it ("sse2" or "neon" for
/// Base, "avx2", "avx512", "avx512vbmi").
constexpr const char* buildName(Build build) {
    switch (build) {
#if defined(__x86_64__)
    case Build::Base: return "sse2";
#else
    case Build::Base: return "neon";
#endif
    case Build::Avx2: return "avx2";
    case Build::Avx512: return "avx512";
    case Build::Avx512Vbmi: return "avx512vbmi";
    }
    return "?";
}

/// The level a build needs.
constexpr Level needs(Build build) {
    switch (build) {
    case Build::Base: return Level::Baseline;
    case Build::Avx2: return Level::V3;
    case Build::Avx512: return Level::V4;
    case Build::Avx512Vbmi: return Level::V4Vbmi;
    }
    return Level::Baseline;
}

/// The builds this program has, by name, lowest first (x86-64: sse2, avx2,
/// avx512, avx512vbmi; aarch64: neon): what tests and benches iterate.
#if defined(__x86_64__)
inline constexpr std::array<const char*, 4> kBuildNames = {"sse2", "avx2", "avx512", "avx512vbmi"};
#else
inline constexpr std::array<const char*, 1> kBuildNames = {"neon"};
#endif

/// The level and each family's build, a line each ("level avx512vbmi (this
/// CPU: ...)", then "  camera  avx512", ...), for `texbake --version`.
std::string report();

/// The families (sorted by name) and the build each uses.
std::vector<std::pair<std::string, std::string>> familyBuilds();

}  // namespace texbake::isa

// The instruction-set choice (src/core/isa.cpp): the CPU's level from CPUID
// and TEXBAKE_ISA's choice per family. Each family's bit-identity tests sit
// beside its module's (tests/noise/test_noise_isa.cpp, ...): every
// variant gives the baseline's and the scalar code's bits, so a CI diff never
// depends on the CPU.

#include <doctest/doctest.h>

#include <Imath/half.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <type_traits>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <sys/wait.h>
#if defined(__x86_64__)
#include <cpuid.h>
#endif
#include <unistd.h>

#include "core/isa.h"
#include "bake/encode.h"
#include "core/random.h"
#include "core/finite.h"
#include "core/sample_batch.h"
#include "mappings/mapping_kernels.h"
#include "noise/kernels.h"
#include "texbake/bake.h"
#include "textures/cells.h"
#include "textures/dot_share.h"
#include "textures/subsample.h"

using namespace texbake;

namespace {

/// `TEXBAKE_ISA=level texbake ARGS` through the shell.
struct LevelRun {
    int status;
    std::string out, err;
};
LevelRun runAtLevel(const std::string& level, const std::string& args) {
    const std::string tag = std::to_string(::getpid()) + "_" + level;
    const std::string o = "/tmp/tb_isa_out_" + tag, e = "/tmp/tb_isa_err_" + tag;
    const std::string cmd = "TEXBAKE_ISA=" + level + " " + TEXBAKE_EXE + " " + args + " >" + o + " 2>" + e + " </dev/null";
    const int rc = std::system(cmd.c_str());
    auto slurpFile = [](const std::string& p) {
        std::ifstream in(p);
        std::stringstream ss;
        ss << in.rdbuf();
        return ss.str();
    };
    LevelRun r{WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurpFile(o), slurpFile(e)};
    std::remove(o.c_str());
    std::remove(e.c_str());
    return r;
}

}  // namespace

TEST_CASE("the CPU's level is the highest x86-64 psABI level whose CPUID bits (and the OS's saved state) it has") {
#if !defined(__x86_64__)
    CHECK(isa::cpu() == isa::Level::Baseline);  // aarch64: one level, neon
    CHECK(std::string(isa::name(isa::cpu())) == "neon");
#else
    // Each level's features as CPUID bits (Intel SDM vol. 2A, CPUID; AMD
    // APM vol. 3 for leaf 0x80000001's LZCNT), the AVX and AVX-512 levels
    // also needing the OS to save their registers (XCR0 bits 1-2, then 5-7):
    // read here with the cpuid instruction, not through core/isa.cpp.
    unsigned a, b, c1, d, b7 = 0, c7 = 0, cx = 0;
    REQUIRE(__get_cpuid(1, &a, &b, &c1, &d));
    __get_cpuid_count(7, 0, &a, &b7, &c7, &d);
    unsigned ext_b, ext_d;
    __get_cpuid(0x80000001u, &a, &ext_b, &cx, &ext_d);
    auto bit = [](unsigned r, int k) { return (r >> k & 1) != 0; };
    unsigned long long xcr0 = 0;
    if (bit(c1, 27)) {  // OSXSAVE: xgetbv is there
        unsigned lo, hi;
        __asm__("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
        xcr0 = (unsigned long long)hi << 32 | lo;
    }
    const bool avxState = (xcr0 & 0x6) == 0x6, zmmState = (xcr0 & 0xe6) == 0xe6;
    const bool v2 = bit(c1, 0) && bit(c1, 9) && bit(c1, 19) && bit(c1, 20) && bit(c1, 23);
    const bool v3 = v2 && avxState && bit(c1, 28) && bit(b7, 5) && bit(b7, 3) && bit(b7, 8) && bit(c1, 29) &&
                    bit(c1, 12) && bit(cx, 5) && bit(c1, 22);
    const bool v4 = v3 && zmmState && bit(b7, 16) && bit(b7, 30) && bit(b7, 28) && bit(b7, 17) && bit(b7, 31);
    const bool vbmi = v4 && bit(c7, 1);
    const int expected = vbmi ? 4 : v4 ? 3 : v3 ? 2 : v2 ? 1 : 0;
    CHECK(int(isa::cpu()) == expected);
#endif
}

TEST_CASE("TEXBAKE_ISA: each level picks each family's best build it runs; unknown or too high is a one-line error") {
    // What each family has (CMakeLists.txt's texbake_isa_family lines, as the
    // issue asked for them): every family base, AVX2 and AVX-512 but EWA (no
    // AVX2 build) and the noise kernels (AVX-512 only with VBMI).
#if defined(__x86_64__)
    const std::vector<std::string> names = {"x86-64", "x86-64-v2", "x86-64-v3", "x86-64-v4", "avx512vbmi"};
    auto expected = [](const std::string& family, int level) -> std::string {
        if (family == "noise") return level >= 4 ? "avx512vbmi" : level >= 2 ? "avx2" : "sse2";
        if (family == "ewa") return level >= 3 ? "avx512" : "sse2";
        return level >= 3 ? "avx512" : level >= 2 ? "avx2" : "sse2";
    };
#else
    const std::vector<std::string> names = {"neon"};
    auto expected = [](const std::string&, int) -> std::string { return "neon"; };
#endif
    const std::vector<std::string> families = {"camera", "cells", "encode", "ewa", "mapping", "noise", "subsample"};
    for (int level = 0; level < int(names.size()); ++level) {
        INFO("TEXBAKE_ISA=" << names[size_t(level)]);
        const LevelRun r = runAtLevel(names[size_t(level)], "--version");
        if (level > int(isa::cpu())) {
            CHECK(r.status == 1);
            CHECK(r.err.rfind("texbake: error: TEXBAKE_ISA=" + names[size_t(level)] + ": " + names[size_t(level)] +
                                  " needs ", 0) == 0);
            CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
            continue;
        }
        REQUIRE(r.status == 0);
        CHECK(r.out.find("level " + names[size_t(level)] + " ") != std::string::npos);
        for (const std::string& f : families) {
            INFO(f);
            const size_t at = r.out.find("\n  " + f + " ");
            REQUIRE(at != std::string::npos);
            const size_t from = r.out.find_first_not_of(' ', at + 3 + f.size());
            CHECK(r.out.substr(from, r.out.find('\n', from) - from) == expected(f, level));
        }
    }
    // The old names are aliases; an unknown one lists the choices.
#if defined(__x86_64__)
    CHECK(runAtLevel("sse2", "--version").out.find("level x86-64 ") != std::string::npos);
#endif
    const std::filesystem::path out = std::filesystem::temp_directory_path() / "tb_isa_unknown.png";
    std::filesystem::remove(out);
    const LevelRun bad = runAtLevel("avx1024", "render " + std::string(TEXBAKE_SOURCE_DIR) +
                                                   "/data/examples/checker_plane_none.json -o " + out.string());
    CHECK(bad.status == 1);
    CHECK(bad.err.rfind("texbake: error: TEXBAKE_ISA=avx1024: unknown instruction set (choices: ", 0) == 0);
    CHECK(std::count(bad.err.begin(), bad.err.end(), '\n') == 1);
    CHECK_FALSE(std::filesystem::exists(out));
}

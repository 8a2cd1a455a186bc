#include <cstdlib>
#include <cstring>

#include "noise/kernels.h"
#include "texbake/error.h"
#include "texbake/version.h"

namespace texbake {

namespace {

bool cpuHas(const char* isa) {
    __builtin_cpu_init();
    if (!std::strcmp(isa, "sse2")) return true;  // the x86-64 baseline
    if (!std::strcmp(isa, "avx2")) return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    if (!std::strcmp(isa, "avx512"))
        return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
               __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512vbmi");
    return false;
}

const NoiseKernels* select() {
    const char* forced = std::getenv("TEXBAKE_ISA");
    if (forced && *forced) {
        const NoiseKernels* k = noiseKernelsFor(forced);
        if (!k)
            throw Error("TEXBAKE_ISA=" + std::string(forced),
                        "unknown or unsupported instruction set on this CPU (choices: sse2, avx2, avx512)");
        return k;
    }
    for (const char* isa : {"avx512", "avx2", "sse2"})
        if (const NoiseKernels* k = noiseKernelsFor(isa)) return k;
    return &sse2::kNoiseKernels;
}

}  // namespace

const NoiseKernels* noiseKernelsFor(const char* isa) {
    if (!cpuHas(isa)) return nullptr;
    if (!std::strcmp(isa, "sse2")) return &sse2::kNoiseKernels;
    if (!std::strcmp(isa, "avx2")) return &avx2::kNoiseKernels;
    if (!std::strcmp(isa, "avx512")) return &avx512::kNoiseKernels;
    return nullptr;
}

const char* isaName() { return noiseKernels().isa; }

const NoiseKernels& noiseKernels() {
    static const NoiseKernels* k = select();
    return *k;
}

}  // namespace texbake

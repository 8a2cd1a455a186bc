// Every instruction-set variant of the hot loops gives the same bits as the
// baseline and as the scalar code, so a CI diff never depends on the CPU.

#include <doctest/doctest.h>

#include <cstring>
#include <random>

#include "noise/kernels.h"

using namespace texbake;

TEST_CASE("batch noise is bit-identical across SSE2, AVX2, AVX-512 and the scalar path") {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> near(-300, 300), far(-1e12, 1e12);
    const size_t n = 4099;  // not a multiple of any vector width
    std::vector<double> x(n), y(n), z(n);
    for (size_t i = 0; i < n; ++i) {
        bool big = i % 7 == 0;
        x[i] = big ? far(rng) : near(rng);
        y[i] = near(rng);
        z[i] = i % 11 == 0 ? far(rng) * 1e10 : near(rng);
    }
    x[5] = NAN;
    y[6] = HUGE_VAL;
    z[8] = 1e300;
    const NoisePeriod periods[] = {{}, {3, 5, 7}, {256, 1, 1000003}};
    for (const NoisePeriod& per : periods)
        for (NoiseVariant variant : {NoiseVariant::Perlin, NoiseVariant::Pbrt}) {
            const NoiseLattice& l = noiseLattice(9, variant);
            std::vector<float> scalar(n);
            for (size_t i = 0; i < n; ++i) scalar[i] = noise(l, x[i], y[i], z[i], per);
            for (const char* isa : {"sse2", "avx2", "avx512"}) {
                const NoiseKernels* k = noiseKernelsFor(isa);
                if (!k) {
                    MESSAGE(isa << " is not available on this CPU: not compared");
                    continue;
                }
                std::vector<float> out(n);
                k->noise(l, x.data(), y.data(), z.data(), out.data(), n, per);
                INFO(isa << ", period (" << per.x << ", " << per.y << ", " << per.z << ")");
                CHECK(std::memcmp(out.data(), scalar.data(), n * sizeof(float)) == 0);
            }
        }
}

// Every instruction-set variant of the hot loops gives the same bits as the
// baseline and as the scalar code, so a CI diff never depends on the CPU.

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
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

// The batch gradient kernel against the scalar noiseGradient (itself checked
// against central differences of noise in test_noise.cpp), bit for bit, on
// the same hard points as batch noise plus points on lattice planes.
// A second set of points, all near the origin but in a few chunks of 64,
// takes the AVX-512 byte-permute path (every |x| < 2³¹, all finite) for
// most chunks, and every length exercises its masked tail.
TEST_CASE("the batch noise gradient is bit-identical to noiseGradient on every instruction set") {
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> near(-300, 300), far(-1e12, 1e12), unit(-3, 3);
    const size_t n = 2053;
    std::vector<double> x(n), y(n), z(n);
    for (size_t i = 0; i < n; ++i) {
        x[i] = i % 7 == 0 ? far(rng) : near(rng);
        y[i] = i % 5 == 0 ? std::floor(near(rng)) : near(rng);  // on a lattice plane: fraction 0
        z[i] = i % 11 == 0 ? far(rng) * 1e10 : near(rng);
    }
    x[5] = NAN;
    y[6] = HUGE_VAL;
    z[8] = 1e300;
    x[9] = -0.0;
    y[10] = std::nextafter(1.0, 0.0);  // the fraction that rounds up to 1 in float
    std::vector<double> nx(n), ny(n), nz(n);
    for (size_t i = 0; i < n; ++i) {
        nx[i] = unit(rng) * 40;
        ny[i] = i % 17 == 0 ? std::floor(unit(rng)) : unit(rng) * 50;
        nz[i] = i % 5 == 0 ? -0.0 : unit(rng);
        if (i % 23 == 0) nx[i] = std::floor(nx[i]);
    }
    nx[64 * 3 + 1] = NAN;            // chunk 3 falls back to the general path
    ny[64 * 7 + 2] = 2147483648.0;   // chunk 7: ⌊y⌋ = 2³¹, just outside the fast range
    nz[64 * 9 + 3] = std::nextafter(1.0, 0.0);
    const NoisePeriod periods[] = {{}, {3, 5, 7}, {256, 1, 1000003}, {4, 8, 0}, {6, 6, 0}};
    int compared = 0;
    for (int set = 0; set < 2; ++set) {
    if (set == 1) x = nx, y = ny, z = nz;
    for (const NoisePeriod& per : periods)
        for (NoiseVariant variant : {NoiseVariant::Perlin, NoiseVariant::Pbrt}) {
            const NoiseLattice& l = noiseLattice(2, variant);
            std::vector<double> sx(n), sy(n), sz(n);
            for (size_t i = 0; i < n; ++i) {
                NoiseGradient g = noiseGradient(l, x[i], y[i], z[i], per);
                sx[i] = g.dx;
                sy[i] = g.dy;
                sz[i] = g.dz;
            }
            for (const char* isa : {"sse2", "avx2", "avx512"}) {
                const NoiseKernels* k = noiseKernelsFor(isa);
                if (!k) continue;
                for (size_t len : {n, size_t(1), size_t(9), size_t(64), size_t(100)}) {
                    std::vector<double> gx(len + 8, 12345.0), gy(len + 8, 12345.0), gz(len + 8, 12345.0);
                    k->gradient(l, x.data(), y.data(), z.data(), len, per, gx.data(), gy.data(), gz.data());
                    INFO(isa << ", point set " << set << ", " << len << " samples, period (" << per.x << ", "
                             << per.y << ", " << per.z << ")");
                    CHECK(std::memcmp(gx.data(), sx.data(), len * sizeof(double)) == 0);
                    CHECK(std::memcmp(gy.data(), sy.data(), len * sizeof(double)) == 0);
                    CHECK(std::memcmp(gz.data(), sz.data(), len * sizeof(double)) == 0);
                    CHECK((gx[len] == 12345.0 && gy[len] == 12345.0 && gz[len] == 12345.0));  // nothing past the end
                }
                ++compared;
            }
        }
    }
    CHECK(compared >= 20);  // SSE2 at least, both point sets, every period and variant
}

// The test above puts a huge coordinate in every chunk of 64, so the AVX-512
// byte-permute path (no period, every |x| < 2³¹) never runs there; these
// inputs are all near the origin so it runs for every chunk but the ones
// holding the planted non-finite values.
TEST_CASE("the AVX-512 byte-permute noise path gives the scalar path's bits, with periods too") {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> near(-2e9, 2e9), unit(-3, 3);
    const size_t n = 64 * 40 + 13;
    std::vector<double> x(n), y(n), z(n);
    for (size_t i = 0; i < n; ++i) {
        // Mostly small, some near ±2³¹ (the fast path's edge), some exactly on lattice points.
        bool edge = i % 13 == 0;
        x[i] = edge ? near(rng) : unit(rng);
        y[i] = i % 17 == 0 ? std::floor(unit(rng)) : unit(rng) * 50;
        z[i] = i % 5 == 0 ? -0.0 : unit(rng);
        if (i % 23 == 0) {  // lattice points, where noise is ±0 and only the sign of zero can differ
            x[i] = std::floor(unit(rng) * 40);
            y[i] = std::floor(unit(rng) * 40);
            z[i] = std::floor(unit(rng));
        }
    }
    x[64 * 3 + 1] = NAN;            // chunk 3 falls back to the general path
    y[64 * 7 + 2] = 2147483648.0;   // chunk 7: ⌊y⌋ = 2³¹, just outside the fast range
    z[64 * 9 + 3] = -2147483648.5;  // chunk 9: ⌊z⌋ = −2³¹ − 1
    // Periods take the byte path too (cells reduced in double as the general
    // path reduces them): powers of two, the table's 256 and multiples of it,
    // the period 1, odd ones, one larger than the coordinates, one per axis.
    const NoisePeriod periods[] = {{}, {4, 8, 0}, {1, 2, 512}, {256, 1024, 16}, {6, 6, 0}, {3, 5, 7}, {1000003, 10, 1}};
    for (const NoisePeriod& per : periods)
    for (NoiseVariant variant : {NoiseVariant::Perlin, NoiseVariant::Pbrt})
        for (int seed : {0, 9}) {
            const NoiseLattice& l = noiseLattice(seed, variant);
            std::vector<float> scalar(n);
            for (size_t i = 0; i < n; ++i) scalar[i] = noise(l, x[i], y[i], z[i], per);
            for (const char* isa : {"sse2", "avx2", "avx512"}) {
                const NoiseKernels* k = noiseKernelsFor(isa);
                if (!k) continue;
                for (size_t len : {n, size_t(1), size_t(17), size_t(64), size_t(100)}) {
                    std::vector<float> out(len + 16, 12345.0f);
                    k->noise(l, x.data(), y.data(), z.data(), out.data(), len, per);
                    INFO(isa << ", seed " << seed << ", " << len << " samples, period (" << per.x << ", " << per.y
                              << ", " << per.z << ")");
                    CHECK(std::memcmp(out.data(), scalar.data(), len * sizeof(float)) == 0);
                    // Nothing written past the end (the vector tail is masked).
                    CHECK(out[len] == 12345.0f);
                }
            }
        }
}

// The fused octave loop against a plain per-sample sum of the scalar noise,
// written out here from pbrt's FBm: whole octaves at full weight, the next
// one faded in by smoothstep(0.3, 0.7, frac(n)).
TEST_CASE("the octave kernels equal pbrt's FBm summed from scalar noise, on every instruction set") {
    std::mt19937_64 rng(8);
    std::uniform_real_distribution<double> pos(-40, 40);
    std::uniform_real_distribution<float> oct(0, 8);
    const size_t n = 300;
    std::vector<double> x(n), y(n), z(n);
    std::vector<float> count(n);
    for (size_t i = 0; i < n; ++i) {
        x[i] = pos(rng);
        y[i] = pos(rng);
        z[i] = pos(rng);
        count[i] = i % 4 == 0 ? 8.0f : i % 4 == 1 ? std::floor(oct(rng)) : oct(rng);
    }
    const NoiseLattice& l = noiseLattice(0, NoiseVariant::Perlin);
    for (bool turbulence : {false, true}) {
        OctaveSettings job;
        job.lattice = &l;
        job.turbulence = turbulence;
        const double scale = 1.5;
        std::vector<double> expected(n);
        for (size_t i = 0; i < n; ++i) {
            double sum = 0, lambda = scale, o = 1;
            double whole = std::floor(count[i]), t = std::clamp((count[i] - whole - 0.3) / 0.4, 0.0, 1.0);
            double fade = t * t * (3 - 2 * t);
            for (int k = 0; k < 8; ++k, lambda *= 1.99, o *= 0.5) {
                double v = noise(l, x[i] * lambda, y[i] * lambda, z[i] * lambda);
                if (!turbulence)
                    sum += o * v * (k < whole ? 1.0 : k == whole ? fade : 0.0);
                else
                    sum += o * (k < whole    ? std::abs(v)
                                : k == whole ? job.absMean + fade * (std::abs(v) - job.absMean)
                                             : job.absMean);
            }
            expected[i] = sum;
        }
        std::vector<float> first;
        for (const char* isa : {"sse2", "avx2", "avx512"}) {
            const NoiseKernels* k = noiseKernelsFor(isa);
            if (!k) continue;
            std::vector<float> out(n);
            k->octaves(job, scale, job.lacunarity(), x.data(), y.data(), z.data(), nullptr, count.data(),
                       out.data(), n);
            INFO(isa << (turbulence ? " turbulence" : " fbm"));
            double worst = 0;
            for (size_t i = 0; i < n; ++i) worst = std::max(worst, std::abs(out[i] - expected[i]));
            CHECK(worst < 1e-5);  // float accumulation of 8 terms ≤ 2 in size
            if (first.empty())
                first = out;
            else
                CHECK(std::memcmp(out.data(), first.data(), n * sizeof(float)) == 0);
            // The same points as M·q with q = M⁻¹·p for a diagonal M with
            // power-of-two entries (exact both ways): the fused affine path
            // must give the same bits.
            const double affine[12] = {2, 0, 0, 0, 0, 0.25, 0, 0, 0, 0, -4, 0};
            std::vector<double> qx(n), qy(n), qz(n);
            for (size_t i = 0; i < n; ++i) {
                qx[i] = x[i] / 2;
                qy[i] = y[i] * 4;
                qz[i] = z[i] / -4;
            }
            std::vector<float> fused(n);
            k->octaves(job, scale, job.lacunarity(), qx.data(), qy.data(), qz.data(), affine, count.data(),
                       fused.data(), n);
            CHECK(std::memcmp(out.data(), fused.data(), n * sizeof(float)) == 0);
        }
    }
}

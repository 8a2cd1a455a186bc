// Every instruction-set variant of the hot loops gives the same bits as the
// baseline and as the scalar code, so a CI diff never depends on the CPU.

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
            for (const char* isa : texbake::isa::kBuildNames) {
                const NoiseKernels* k = noiseKernelsFor(isa);
                if (!k) {
                    MESSAGE(std::string(isa) << ": the noise kernels have no such build, or this CPU cannot run it: not compared");
                    continue;
                }
                std::vector<float> out(n);
                k->noise(l, x.data(), y.data(), z.data(), out.data(), n, per);
                INFO(std::string(isa) << ", period (" << per.x << ", " << per.y << ", " << per.z << ")");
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
            for (const char* isa : texbake::isa::kBuildNames) {
                const NoiseKernels* k = noiseKernelsFor(isa);
                if (!k) continue;
                for (size_t len : {n, size_t(1), size_t(9), size_t(64), size_t(100)}) {
                    std::vector<double> gx(len + 8, 12345.0), gy(len + 8, 12345.0), gz(len + 8, 12345.0);
                    k->gradient(l, x.data(), y.data(), z.data(), len, per, gx.data(), gy.data(), gz.data());
                    INFO(std::string(isa) << ", point set " << set << ", " << len << " samples, period (" << per.x << ", "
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
            for (const char* isa : texbake::isa::kBuildNames) {
                const NoiseKernels* k = noiseKernelsFor(isa);
                if (!k) continue;
                for (size_t len : {n, size_t(1), size_t(17), size_t(64), size_t(100)}) {
                    std::vector<float> out(len + 16, 12345.0f);
                    k->noise(l, x.data(), y.data(), z.data(), out.data(), len, per);
                    INFO(std::string(isa) << ", seed " << seed << ", " << len << " samples, period (" << per.x << ", " << per.y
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
        for (const char* isa : texbake::isa::kBuildNames) {
            const NoiseKernels* k = noiseKernelsFor(isa);
            if (!k) continue;
            std::vector<float> out(n);
            k->octaves(job, scale, job.lacunarity(), x.data(), y.data(), z.data(), nullptr, count.data(),
                       out.data(), n);
            INFO(std::string(isa) << (turbulence ? " turbulence" : " fbm"));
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

/// An octave sum's settings: the lattice, fbm or turbulence, the period.
OctaveSettings octaveJob(const NoiseLattice& l, bool turbulence, const NoisePeriod& per) {
    OctaveSettings job;
    job.lattice = &l;
    job.turbulence = turbulence;
    job.period = per;
    return job;
}

// The octave kernels' shortcuts, each against the path it stands for: a
// chunk whose y and z (or any axis) are one value (a tile row of the bake
// grid, z on the plane) is split once per octave on AVX-512 — against SSE2,
// which splits every lane, bit for bit; a chunk inside the split's range for
// the low octaves only switches to the checked path as λ grows; an octave
// every sample of a chunk has whole is summed without the per-sample weight
// — against the same samples when one of the chunk's counts is lowered, so
// that octave goes through the general weights. And every result within
// float rounding of pbrt's FBm summed from scalar noise (written out here).
TEST_CASE("the octave kernels' shortcuts (uniform axes, the range bound, whole octaves) keep their bits") {
    std::mt19937_64 rng(21);
    std::uniform_real_distribution<double> pos(-40, 40);
    const size_t kChunk = 64;
    // Chunk c's layout: which axes are uniform, and the scale of y.
    struct Layout {
        unsigned uniform;  ///< bits 0, 1, 2: x, y, z the same over the chunk
        double yValue;     ///< the uniform y (bit 1), else the centre of y's spread
    };
    const Layout layouts[] = {
        {6, 0.37},                  // a tile row on the plane: y and z uniform
        {7, -3.25},                 // all three
        {1, 0},                     // x only
        {2, -0.0},                  // y = −0
        {6, 2147483647.0 / 6.0},    // in the split's range for λ ≤ ~6 only (λ grows by 1.99)
        {4, 2147483647.0 / 6.0},    // the same with y varying: the vector split's range test
        {4, -2147483647.0 / 3.0},
        {6, 1e9},                   // outside it from the first octave on
        {6, 12.0},                  // on lattice lines
        {2, NAN},                   // a NaN axis: the general path
    };
    // Then rows: runs of chunks with the same y and z (a row of the plane),
    // whose hashes the AVX-512 path tables from a row's second chunk on —
    // runs of 4 and 3, one whose z changes in its third chunk, one whose y
    // changes in its second, and one that is the chunk before the tail.
    struct Row {
        size_t chunks;
        double y, z;
        size_t changeAt;  ///< from this chunk of the run on, y or z is another
        bool changeY;
    };
    const Row rows[] = {{4, 0.37, 5.5, 99, false}, {3, -7.1, -2.2, 99, false}, {4, 3.3, 0.75, 2, false},
                        {3, 12.0, -4.0, 1, true},  {2, 1e9 / 3, 2.5, 99, false}, {1, -0.3, 0.3, 99, false}};
    size_t rowChunks = 0;
    for (const Row& r : rows) rowChunks += r.chunks;
    const size_t chunks = std::size(layouts), n = (chunks + rowChunks) * kChunk + 5;  // and a short tail
    std::vector<double> x(n), y(n), z(n);
    for (size_t c = 0; c < chunks; ++c) {
        const Layout& L = layouts[c];
        const double ux = pos(rng), uz = pos(rng);
        for (size_t i = c * kChunk; i < (c + 1) * kChunk; ++i) {
            x[i] = L.uniform & 1 ? ux : pos(rng);
            y[i] = L.uniform & 2 ? L.yValue : L.yValue + pos(rng);
            z[i] = L.uniform & 4 ? uz : pos(rng);
        }
    }
    size_t at = chunks * kChunk;
    for (const Row& r : rows)
        for (size_t c = 0; c < r.chunks; ++c)
            for (size_t i = 0; i < kChunk; ++i, ++at) {
                const bool changed = c >= r.changeAt;
                x[at] = pos(rng);
                y[at] = changed && r.changeY ? r.y + 1.5 : r.y;
                z[at] = changed && !r.changeY ? r.z - 0.5 : r.z;
            }
    for (; at < n; ++at) {  // the tail continues the last row
        x[at] = pos(rng);
        y[at] = rows[std::size(rows) - 1].y;
        z[at] = rows[std::size(rows) - 1].z;
    }
    for (bool turbulence : {false, true})
        for (const NoisePeriod& per : {NoisePeriod{}, NoisePeriod{8, 16, 4}})
        for (NoiseVariant variant : {NoiseVariant::Perlin, NoiseVariant::Pbrt}) {
            const NoiseLattice& l = noiseLattice(3, variant);
            const OctaveSettings job = octaveJob(l, turbulence, per);
            const double scale = 1.0;
            std::vector<float> all8(n, 8.0f), lowered = all8;
            for (size_t c = 0; c * kChunk < n; ++c) lowered[c * kChunk] = 6.5f;  // one sample per chunk
            std::vector<float> sse2;
            for (const char* isa : texbake::isa::kBuildNames) {
                const NoiseKernels* k = noiseKernelsFor(isa);
                if (!k) continue;
                INFO(std::string(isa) << (turbulence ? " turbulence" : " fbm") << (per.any() ? ", periodic" : "")
                         << (variant == NoiseVariant::Pbrt ? ", pbrt's gradients" : ""));
                std::vector<float> out(n), outLowered(n);
                k->octaves(job, scale, job.lacunarity(), x.data(), y.data(), z.data(), nullptr, all8.data(),
                           out.data(), n);
                k->octaves(job, scale, job.lacunarity(), x.data(), y.data(), z.data(), nullptr, lowered.data(),
                           outLowered.data(), n);
                size_t wrongWhole = 0;
                double worst = 0;
                for (size_t i = 0; i < n; ++i) {
                    if (i % kChunk != 0) wrongWhole += std::memcmp(&out[i], &outLowered[i], sizeof(float)) != 0;
                    double sum = 0, lambda = scale, o = 1;
                    NoisePeriod p = per;
                    for (int oct = 0; oct < 8; ++oct, lambda *= job.lacunarity(), o *= 0.5) {
                        const double v = noise(l, x[i] * lambda, y[i] * lambda, z[i] * lambda, p);
                        sum += o * (turbulence ? std::abs(v) : v);
                        if (p.any()) p = {2 * p.x, 2 * p.y, 2 * p.z};
                    }
                    worst = std::max(worst, std::abs(out[i] - sum));
                }
                CHECK(wrongWhole == 0);
                CHECK(worst < 1e-5);
                if (sse2.empty())
                    sse2 = out;
                else
                    CHECK(std::memcmp(out.data(), sse2.data(), n * sizeof(float)) == 0);
            }
        }
}

// The row tables (noise/kernels_row.inc: every build but VBMI's tables a
// row's gradients as gx·x + ty) against Perlin's hash chain, bit for bit:
// each octave of the sum recomputed here from the batch noise kernel, which
// takes the chain (no row tables), and summed in the kernel's order (o +=
// amp·v, or amp·|v|, amp *= ω, λ *= lacunarity). The rows: x a ramp, as a
// plane's row (8 samples within 8 cells: the permuted window), a steep ramp
// (wider groups: the gather), a ramp across the table's wrap (cell 255 to
// 0), random x, a row broken by a NaN x, and one chunk with the same cells
// and other fractions than the row before it (its tables kept, ty made
// again).
TEST_CASE("the row tables give the hash chain's bits, octave by octave") {
    const size_t kChunk = 64;
    struct Row {
        double x0, dx, y, z;
        size_t chunks;
    };
    const Row rows[] = {{0.001, 4.0 / 1024, 0.37, 0.37, 5},   {-3.0, 0.9, 2.6, -1.2, 3},
                        {255.2 / 128, 0.011, 7.9, 0.1, 4},  {0, 0, -5.5, 3.25, 3},
                        {1.0, 0.004, 1.25, 0.37, 3},        {1.0, 0.004, 1.75, 0.37, 2}};
    size_t n = 5;  // and a short tail
    for (const Row& r : rows) n += r.chunks * kChunk;
    std::vector<double> x(n), y(n), z(n);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> pos(-40, 40);
    size_t at = 0;
    for (size_t ri = 0; ri < std::size(rows); ++ri) {
        const Row& r = rows[ri];
        for (size_t i = 0; i < r.chunks * kChunk; ++i, ++at) {
            x[at] = r.dx == 0 ? pos(rng) : r.x0 + r.dx * double(i);
            y[at] = r.y;
            z[at] = r.z;
        }
        if (ri == 1) x[at - 70] = NAN;
    }
    for (; at < n; ++at) {
        x[at] = 0.5 + 0.01 * double(at);
        y[at] = 1.75;
        z[at] = 0.37;
    }
    for (bool turbulence : {false, true})
        for (const NoisePeriod& per : {NoisePeriod{}, NoisePeriod{8, 16, 4}, NoisePeriod{300, 0, 0}})
            for (NoiseVariant variant : {NoiseVariant::Perlin, NoiseVariant::Pbrt}) {
                const NoiseLattice& l = noiseLattice(7, variant);
                const OctaveSettings job = octaveJob(l, turbulence, per);
                const double scale = 1.5;
                std::vector<float> all8(n, 8.0f);
                for (const char* isa : texbake::isa::kBuildNames) {
                    const NoiseKernels* k = noiseKernelsFor(isa);
                    if (!k) continue;
                    INFO(std::string(isa) << (turbulence ? " turbulence" : " fbm") << ", period " << per.x << ' '
                                          << per.y << ' ' << per.z
                                          << (variant == NoiseVariant::Pbrt ? ", pbrt's gradients" : ""));
                    std::vector<float> out(n), expect(n, 0.0f), v(n);
                    k->octaves(job, scale, job.lacunarity(), x.data(), y.data(), z.data(), nullptr, all8.data(),
                               out.data(), n);
                    std::vector<double> sx(n), sy(n), sz(n);
                    double lambda = scale;
                    float amp = 1;
                    NoisePeriod p = per;
                    for (int oct = 0; oct < 8; ++oct) {
                        for (size_t i = 0; i < n; ++i) {
                            sx[i] = x[i] * lambda;
                            sy[i] = y[i] * lambda;
                            sz[i] = z[i] * lambda;
                        }
                        k->noise(l, sx.data(), sy.data(), sz.data(), v.data(), n, p);
                        for (size_t i = 0; i < n; ++i) expect[i] += amp * (turbulence ? std::abs(v[i]) : v[i]);
                        lambda *= job.lacunarity();
                        amp *= job.omega;
                        if (p.any()) p = {2 * p.x, 2 * p.y, 2 * p.z};
                    }
                    size_t wrong = 0;
                    for (size_t i = 0; i < n; ++i) wrong += std::memcmp(&out[i], &expect[i], sizeof(float)) != 0;
                    CHECK(wrong == 0);
                }
            }
}

// The sub-sampling loops (textures/subsample.inc, one build per ISA) against
// each other, every output array byte for byte, for uniform strata with
// jitter and weights and for per-sample strata with and without jitter; and
// without jitter against the strata's centres written out here: sub-sample
// (row, col) of m × m sits at ((col + ½)/m − ½, (row + ½)/m − ½) pixel
// steps, its (u, v) moved by dudx, dudy, dvdx, dvdy times those.
TEST_CASE("the sub-sampling loops give the same bits on every instruction set, and the strata's centres") {
    std::mt19937_64 rng(21);
    std::uniform_real_distribution<double> d(-3, 3);
    const size_t n = 157;
    texbake::SampleBatch in;
    in.resize(n);
    auto fill3 = [&](auto& a) {
        using T = typename std::remove_reference_t<decltype(a.x)>::value_type;
        for (size_t i = 0; i < n; ++i) a.x[i] = T(d(rng)), a.y[i] = T(d(rng)), a.z[i] = T(d(rng));
    };
    fill3(in.p), fill3(in.nrm), fill3(in.dpdu), fill3(in.dpdv), fill3(in.dndu), fill3(in.dndv), fill3(in.dpdx), fill3(in.dpdy);
    for (size_t i = 0; i < n; ++i) {
        in.u[i] = d(rng), in.v[i] = d(rng);
        in.dudx[i] = float(d(rng)), in.dudy[i] = float(d(rng)), in.dvdx[i] = float(d(rng)), in.dvdy[i] = float(d(rng));
        in.pixel[i] = uint32_t(rng());
        in.hit[i] = uint8_t(i % 5 != 0);
    }
    std::vector<uint8_t> strata(n);
    for (size_t i = 0; i < n; ++i) strata[i] = uint8_t(1 + rng() % 6);
    // Every array of a batch, as bytes.
    auto arrays = [](const texbake::SampleBatch& b) {
        std::vector<std::pair<const void*, size_t>> a;
        auto add3 = [&](const auto& v) {
            for (const auto* c : {&v.x, &v.y, &v.z}) a.push_back({c->data(), c->size() * sizeof((*c)[0])});
        };
        add3(b.p), add3(b.nrm), add3(b.dpdu), add3(b.dpdv), add3(b.dndu), add3(b.dndv), add3(b.dpdx), add3(b.dpdy);
        for (const auto* c : {&b.u, &b.v}) a.push_back({c->data(), c->size() * sizeof(double)});
        for (const auto* c : {&b.dudx, &b.dudy, &b.dvdx, &b.dvdy}) a.push_back({c->data(), c->size() * sizeof(float)});
        a.push_back({b.pixel.data(), b.pixel.size() * sizeof(uint32_t)});
        a.push_back({b.hit.data(), b.hit.size()});
        return a;
    };
    auto same = [&](const texbake::SampleBatch& a, const texbake::SampleBatch& b) {
        if (a.n != b.n) return false;
        const auto x = arrays(a), y = arrays(b);
        for (size_t k = 0; k < x.size(); ++k)
            if (x[k].second != y[k].second || std::memcmp(x[k].first, y[k].first, x[k].second) != 0) return false;
        return true;
    };
    int compared = 0;
    for (int form = 0; form < 3; ++form) {  // uniform 3×3 with weights; per sample, jittered; per sample, centres
        texbake::SampleBatch base;
        std::vector<float> baseWeight;
        for (const char* isa : texbake::isa::kBuildNames) {
            if (!texbake::subsampleKernelsFor(isa)) continue;
            const texbake::SubsampleKernels& k = *texbake::subsampleKernelsFor(isa);
            texbake::SampleBatch out;
            std::vector<float> weight;
            // Sized and keyed as subsampleBatch does it (pattern.cpp).
            size_t total = 0;
            for (size_t i = 0; i < n; ++i) total += form == 0 ? 9 : size_t(strata[i]) * strata[i];
            out.resize(total);
            weight.resize(total);
            std::vector<uint32_t> key(36);
            for (uint32_t j = 0; j < 36; ++j) key[j] = texbake::hash32Key(j, 77u);
            if (form == 0) k.uniform(in, 3, key.data(), out, weight.data());
            else k.perSample(in, strata.data(), form == 1 ? key.data() : nullptr, out);
            INFO(std::string(isa) << ", form " << form);
            if (base.n == 0) {
                base = out;
                baseWeight = weight;
            } else {
                CHECK(same(out, base));
                CHECK(std::memcmp(weight.data(), baseWeight.data(), weight.size() * sizeof(float)) == 0);
            }
            ++compared;
            if (form == 2) {  // the strata's centres
                size_t o = 0, wrong = 0;
                for (size_t i = 0; i < n; ++i) {
                    const int m = strata[i];
                    for (int row = 0; row < m; ++row)
                        for (int col = 0; col < m; ++col, ++o) {
                            const double dx = (col + 0.5) / m - 0.5, dy = (row + 0.5) / m - 0.5;
                            const double u = in.u[i] + dx * in.dudx[i] + dy * in.dudy[i];
                            const double v = in.v[i] + dx * in.dvdx[i] + dy * in.dvdy[i];
                            // (the loops step by 1/m rounded to float: within 1e-7 here)
                            wrong += std::abs(out.u[o] - u) > 1e-6 || std::abs(out.v[o] - v) > 1e-6 ||
                                     out.pixel[o] != in.pixel[i] || out.hit[o] != in.hit[i] ||
                                     std::abs(out.dudx[o] - in.dudx[i] / m) > 1e-6f;
                        }
                }
                CHECK(o == out.n);
                CHECK(wrong == 0);
            }
        }
    }
    CHECK(compared >= 3);  // SSE2 at least, each form
}

TEST_CASE("the checkerboards' inside-one-cell loops agree with floor on every instruction set") {
    // Expected from std::floor directly: a box [x − e, x + e] (e = (|dx| +
    // |dy|)/2) inside one cell on every axis means equal floors at both
    // ends; then the weight is the parity of the floors' sum. Coordinates
    // whose box reaches ±2³⁰, or that are not finite, must be left general.
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> pos(-50, 50), unit(0, 1);
    const size_t n = 2053;  // not a multiple of any vector width
    std::vector<double> p3[3];
    std::vector<float> s2[2], d[6];
    for (auto& v : p3) v.resize(n);
    for (auto& v : s2) v.resize(n);
    for (auto& v : d) v.resize(n);
    const double special[] = {0x1p30 - 0.25, -0x1p30 + 0.25, 0x1p30, 3e9, NAN, INFINITY, -0.0, 1.0, -1.0};
    for (size_t i = 0; i < n; ++i) {
        for (int k = 0; k < 3; ++k) {
            p3[k][i] = i % 37 == 0 ? special[(i / 37 + k) % 9] : pos(rng);
            if (i % 5 == 0) p3[k][i] = std::round(p3[k][i]);  // on an edge
        }
        for (int k = 0; k < 2; ++k) s2[k][i] = float(p3[k][i]);
        const double w = std::pow(10.0, -5 + 5 * unit(rng));
        for (auto& v : d) v[i] = float(w * (unit(rng) - 0.5));
    }
    auto expected = [](int axes, const double* x, const float* dx, const float* dy, float& w, unsigned char& g) {
        double sum = 0;
        bool general = false;
        for (int k = 0; k < axes; ++k) {
            const double e = 0.5 * (std::abs(double(dx[k])) + std::abs(double(dy[k])));
            const double lo = x[k] - e, hi = x[k] + e;
            if (!(std::abs(lo) < 0x1p30 && std::abs(hi) < 0x1p30) || std::floor(lo) != std::floor(hi)) general = true;
            else sum += std::floor(lo);
        }
        g = general;
        if (!general) w = float(std::fmod(std::abs(sum), 2.0));
    };
    int compared = 0;
    for (const char* isa : texbake::isa::kBuildNames) {
        const CellKernels* k = cellKernelsFor(isa);
        if (!k) continue;
        INFO(std::string(isa));
        std::vector<float> w2(n), w3(n);
        std::vector<unsigned char> g2(n), g3(n);
        k->inside2D(s2[0].data(), s2[1].data(), d[0].data(), d[1].data(), d[2].data(), d[3].data(), n, w2.data(),
                    g2.data());
        const double* p[3] = {p3[0].data(), p3[1].data(), p3[2].data()};
        const float* dx[3] = {d[0].data(), d[2].data(), d[4].data()};
        const float* dy[3] = {d[1].data(), d[3].data(), d[5].data()};
        k->inside3D(p, dx, dy, n, w3.data(), g3.data());
        size_t wrong = 0, inside = 0;
        for (size_t i = 0; i < n; ++i) {
            const double x2[2] = {s2[0][i], s2[1][i]}, x3[3] = {p3[0][i], p3[1][i], p3[2][i]};
            const float ex2[2] = {d[0][i], d[2][i]}, ey2[2] = {d[1][i], d[3][i]};
            const float ex3[3] = {d[0][i], d[2][i], d[4][i]}, ey3[3] = {d[1][i], d[3][i], d[5][i]};
            float e2 = -1, e3 = -1;
            unsigned char h2, h3;
            expected(2, x2, ex2, ey2, e2, h2);
            expected(3, x3, ex3, ey3, e3, h3);
            wrong += g2[i] != h2 || (!h2 && w2[i] != e2) || g3[i] != h3 || (!h3 && w3[i] != e3);
            inside += !h2 + !h3;
        }
        CHECK(wrong == 0);
        CHECK(inside > n);  // both outcomes occur
        CHECK(inside < 2 * n - 100);
        ++compared;
    }
    CHECK(compared >= 1);
}

TEST_CASE("the dots' cell loops agree with floor and the period's table on every instruction set") {
    // Expected from std::floor and int64 arithmetic directly: the box
    // [x − e + ½, x + e + ½] (e = (|dx| + |dy|)/2) floored at both ends on
    // each axis; more than three cells on an axis, or an end at or past
    // ±2³⁰, or not finite: whole 1. Three cells on an axis: whole 2 and the
    // spans in keep. Else each of the 2 × 2 cells from (r0, c0) is kept if
    // the box reaches it and its place in the period, (r mod ps, c mod pt),
    // has its bit set. Two periods: the lattice's 256 × 256 (the loops'
    // mask) and 7 × 13 (their division), each with a random table.
    std::mt19937_64 rng(23);
    std::uniform_real_distribution<double> pos(-300, 300), unit(0, 1);
    const size_t n = 2053;  // not a multiple of any vector width
    std::vector<double> x[2], d[4];
    for (auto& v : x) v.resize(n);
    for (auto& v : d) v.resize(n);
    const double special[] = {0x1p30 - 0.75, -0x1p30 + 0.25, 0x1p30, -3e9, NAN, INFINITY, -0.0, 0.5, -0.5};
    for (size_t i = 0; i < n; ++i) {
        for (int k = 0; k < 2; ++k) {
            x[k][i] = i % 37 == k ? special[(i / 37) % 9] : pos(rng);
            if (i % 5 == 0) x[k][i] = std::round(x[k][i]) + 0.5;  // a box end on a cell's edge
        }
        const double w = std::pow(10.0, -4 + 4.8 * unit(rng));  // up to ~6 cells across
        for (auto& v : d) v[i] = w * (unit(rng) - 0.5);
    }
    int compared = 0;
    for (const int32_t period : {256, 0}) {
        const int32_t ps = period ? period : 7, pt = period ? period : 13;
        std::vector<uint32_t> bits(size_t(ps * pt + 31) / 32);
        for (auto& b : bits) b = uint32_t(rng());
        auto dotted = [&](int64_t r, int64_t c) {
            const int64_t i = ((r % ps) + ps) % ps, j = ((c % pt) + pt) % pt, k = j * ps + i;
            return (bits[size_t(k) / 32] >> (k % 32)) & 1;
        };
        for (const char* isa : texbake::isa::kBuildNames) {
            const CellKernels* k = cellKernelsFor(isa);
            if (!k) continue;
            INFO(std::string(isa) << ", period " << ps << " x " << pt);
            std::vector<int32_t> r0(n), c0(n);
            std::vector<unsigned char> keep(n), whole(n);
            k->dotCells(x[0].data(), x[1].data(), d[0].data(), d[1].data(), d[2].data(), d[3].data(), n, bits.data(),
                        ps, pt, r0.data(), c0.data(), keep.data(), whole.data());
            size_t wrong = 0, wholes = 0, threes = 0, kept = 0, two = 0;
            for (size_t i = 0; i < n; ++i) {
                int64_t lo[2], hi[2];
                bool w = false;
                for (int a = 0; a < 2; ++a) {
                    const double e = 0.5 * (std::abs(d[2 * a][i]) + std::abs(d[2 * a + 1][i]));
                    const double l = x[a][i] - e + .5, h = x[a][i] + e + .5;
                    if (!(std::abs(l) < 0x1p30 && std::abs(h) < 0x1p30)) {
                        w = true;
                        continue;
                    }
                    lo[a] = int64_t(std::floor(l));
                    hi[a] = int64_t(std::floor(h));
                    w = w || hi[a] - lo[a] > 2;
                }
                const bool three = !w && (hi[0] - lo[0] == 2 || hi[1] - lo[1] == 2);
                wholes += w;
                threes += three;
                const int expectedWhole = w ? 1 : three ? 2 : 0;
                if (whole[i] != expectedWhole) {
                    ++wrong;
                    continue;
                }
                if (w) continue;
                if (three) {
                    wrong += r0[i] != lo[0] || c0[i] != lo[1] || keep[i] != ((hi[0] - lo[0]) | (hi[1] - lo[1]) << 2);
                    continue;
                }
                int m = 0;
                for (int q = 0; q < 4; ++q) {
                    const int64_t r = lo[0] + (q & 1), c = lo[1] + (q >> 1);
                    if (r <= hi[0] && c <= hi[1] && dotted(r, c)) m |= 1 << q;
                }
                two += hi[0] > lo[0] || hi[1] > lo[1];
                kept += m != 0;
                wrong += r0[i] != lo[0] || c0[i] != lo[1] || keep[i] != m;
            }
            CHECK(wrong == 0);
            CHECK(wholes > 50);  // every outcome occurs
            CHECK(threes > 50);
            CHECK(kept > n / 4);
            CHECK(two > n / 4);
            ++compared;
        }
    }
    CHECK(compared >= 2);
}

TEST_CASE("the dots' share loops give dotShare's bits on every ISA; halfPlaneCoverage is the trapezoid's CDF") {
    // halfPlaneCoverage, written as selects so the loops vectorise, against
    // the trapezoid's distribution written out case by case: the sum of two
    // uniform variables of widths p ≥ q is 0 below −(p + q)/2, rises as a
    // parabola to −(p − q)/2, linearly to (p − q)/2, as a parabola to 1 at
    // (p + q)/2; a box under 10⁻¹² is a step at 0. The same operations, so
    // equal to the bit.
    auto trapezoid = [](double d, double p, double q) {
        if (p < q) std::swap(p, q);
        if (!(p > 1e-12)) return d > 0 ? 1.0 : 0.0;
        const double a1 = 0.5 * (p - q), a2 = 0.5 * (p + q);
        if (d >= a2) return 1.0;
        if (d <= -a2) return 0.0;
        if (std::abs(d) <= a1) return 0.5 + d / p;
        return d > 0 ? 1 - (a2 - d) * (a2 - d) / (2 * p * q) : (d + a2) * (d + a2) / (2 * p * q);
    };
    std::mt19937_64 rng(31);
    std::uniform_real_distribution<double> unit(0, 1), sym(-1, 1);
    size_t differ = 0;
    for (int k = 0; k < 200000; ++k) {
        const double p = k % 7 == 0 ? 0.0 : std::pow(10.0, -14 + 14 * unit(rng));
        const double q = k % 5 == 0 ? 0.0 : unit(rng) * p * 2;
        const double d = k % 11 == 0 ? 0.5 * (p + q) * (k % 2 ? 1 : -1) : 1.2 * (p + q) * sym(rng);
        const double a = halfPlaneCoverage(d, p, q), b = trapezoid(d, p, q);
        differ += std::memcmp(&a, &b, sizeof a) != 0;
    }
    CHECK(differ == 0);
    // The loops against dotShare called here, over pieces of 10⁻⁴ to 1 cell
    // and dots at up to 0.8 cells (outside, inside and on the edge all occur),
    // degenerate pieces (an axis zero, both parallel, a point) and dots
    // centred on the piece's centre.
    const size_t pieces = 997, n = 4099;
    std::vector<double> ps(pieces), pt(pieces), psx(pieces), psy(pieces), ptx(pieces), pty(pieces);
    for (size_t j = 0; j < pieces; ++j) {
        const double w = std::pow(10.0, -4 + 4 * unit(rng));
        ps[j] = 200 * sym(rng), pt[j] = 200 * sym(rng);
        psx[j] = w * sym(rng), psy[j] = w * sym(rng), ptx[j] = w * sym(rng), pty[j] = w * sym(rng);
        if (j % 9 == 1) psy[j] = pty[j] = 0;
        if (j % 9 == 2) psy[j] = 0.5 * psx[j], pty[j] = 0.5 * ptx[j];
        if (j % 9 == 3) psx[j] = psy[j] = ptx[j] = pty[j] = 0;
    }
    std::vector<uint32_t> piece(n);
    std::vector<double> cs(n), ct(n);
    for (size_t i = 0; i < n; ++i) {
        piece[i] = uint32_t(rng() % pieces);
        const double r = i % 13 == 0 ? 0.0 : 0.8 * unit(rng), a = 6.283185307179586 * unit(rng);
        cs[i] = ps[piece[i]] + r * std::cos(a);
        ct[i] = pt[piece[i]] + r * std::sin(a);
    }
    int compared = 0;
    for (const char* isa : texbake::isa::kBuildNames) {
        const CellKernels* k = cellKernelsFor(isa);
        if (!k) continue;
        INFO(std::string(isa));
        std::vector<double> share(n);
        k->dotShares(ps.data(), pt.data(), psx.data(), psy.data(), ptx.data(), pty.data(), piece.data(), cs.data(),
                     ct.data(), n, share.data());
        size_t wrong = 0, sides[3] = {0, 0, 0};
        for (size_t i = 0; i < n; ++i) {
            const uint32_t j = piece[i];
            const double e = dotShare(ps[j], pt[j], psx[j], psy[j], ptx[j], pty[j], cs[i], ct[i]);
            wrong += std::memcmp(&e, &share[i], sizeof e) != 0;
            ++sides[dotSide(ps[j], pt[j], psx[j], psy[j], ptx[j], pty[j], cs[i], ct[i])];
        }
        CHECK(wrong == 0);
        CHECK(sides[kOutside] > 200);
        CHECK(sides[kInside] > 200);
        CHECK(sides[kEdge] > 200);
        ++compared;
    }
    CHECK(compared >= 1);
}

TEST_CASE("the 8-bit sRGB encode loops give srgbEncode8Exact's codes on every instruction set") {
    // Expected: srgbEncode8Exact (the formula, rounded), independent of the
    // table the loops read. Values: every 997th bit pattern of [0, 2], the
    // two floats each side of every code's first float, negatives,
    // subnormals, NaN and infinities, and the background where hit is 0.
    std::vector<float> x;
    for (uint32_t b = 0; b <= 0x40000000u; b += 997) {
        float v;
        std::memcpy(&v, &b, 4);
        x.push_back(v);
    }
    for (uint32_t b = 1; b < 0x3f800000u;) {  // each code's first float, by bisection on the formula
        float v;
        std::memcpy(&v, &b, 4);
        const int code = srgbEncode8Exact(v);
        if (code == 255) break;
        uint32_t lo = b, hi = 0x3f800001u;
        while (lo < hi) {
            const uint32_t mid = lo + (hi - lo) / 2;
            float m;
            std::memcpy(&m, &mid, 4);
            if (srgbEncode8Exact(m) > code) hi = mid;
            else lo = mid + 1;
        }
        for (uint32_t d = lo - 2; d <= lo + 2; ++d) {
            float m;
            std::memcpy(&m, &d, 4);
            x.push_back(m);
        }
        b = lo;
    }
    for (float v : {-0.0f, -1.0f, -1e30f, 1e-40f, 1e-30f, 1.0f, 0.99999994f, 3.0f, INFINITY, -INFINITY, NAN})
        x.push_back(v);
    std::vector<uint8_t> hit(x.size());
    for (size_t i = 0; i < x.size(); ++i) hit[i] = i % 13 != 0;
    const float bg = 0.25f;
    int compared = 0;
    for (const char* isa : texbake::isa::kBuildNames) {
        const EncodeKernels* k = encodeKernelsFor(isa);
        if (!k) continue;
        INFO(std::string(isa));
        std::vector<uint8_t> codes(x.size());
        k->srgb8(x.data(), bg, hit.data(), x.size(), srgb8Buckets(), codes.data());
        size_t wrong = 0;
        for (size_t i = 0; i < x.size(); ++i) wrong += codes[i] != srgbEncode8Exact(hit[i] ? x[i] : bg);
        CHECK(wrong == 0);
        ++compared;
    }
    CHECK(compared >= 1);
    MESSAGE(x.size() << " values on " << compared << " instruction sets");
}

// The half encode loop (half files: EXR, TIFF) against Imath's own
// conversion, an independent implementation and the one every half output
// went through until now. This file, like bake.cpp, is built without F16C,
// so Imath takes its software path (round to nearest even; a NaN keeps its
// top mantissa bits, at least one set). Values: every half as a float and
// the two floats either side of it, every midpoint between neighbouring
// halves (ties to even) and the floats either side of it, both signs, NaNs
// with high, low and no payload bits, the overflow and denormal bounds,
// 2^22 random bit patterns, and the background where hit is 0. texbake
// saturates where Imath overflows: a finite value beyond ±65504 is clamped
// to it before Imath converts it here (written out, not bake.cpp's).
TEST_CASE("the half encode loops give Imath's half bits on every instruction set, saturated at ±65504") {
    auto fromBits = [](uint32_t b) {
        float v;
        std::memcpy(&v, &b, 4);
        return v;
    };
    auto bitsOf = [](float v) {
        uint32_t b;
        std::memcpy(&b, &v, 4);
        return b;
    };
    std::vector<float> x;
    for (uint32_t h = 0; h < 0x10000u; ++h) {
        Imath::half a;
        a.setBits(uint16_t(h));
        const uint32_t b = bitsOf(float(a));
        for (uint32_t d = b - 2; d != b + 3; ++d) x.push_back(fromBits(d));
        if ((h & 0x7fffu) < 0x7bffu) {  // finite and not the largest: the midpoint to the next
            Imath::half next;
            next.setBits(uint16_t(h + 1));
            const uint32_t mid = bitsOf((float(a) + float(next)) / 2);  // exact: 11 bits of 24
            for (uint32_t d = mid - 1; d != mid + 2; ++d) x.push_back(fromBits(d));
        }
    }
    for (uint32_t b : {0x7f800000u, 0x7f800001u, 0x7f801fffu, 0x7f802000u, 0x7fc00000u, 0x7fffffffu, 0xff800001u,
                       0xffc00000u, 0x477fefffu, 0x477ff000u, 0x477fffffu, 0x33000000u, 0x33000001u, 0xb3000001u,
                       0x387fffffu, 0x38800000u, 0x00000001u, 0x80000000u})
        x.push_back(fromBits(b));
    std::mt19937 rng(41);
    for (int i = 0; i < (1 << 22); ++i) x.push_back(fromBits(uint32_t(rng())));
    std::vector<uint8_t> hit(x.size());
    for (size_t i = 0; i < x.size(); ++i) hit[i] = i % 17 != 0;
    const float bg = 0.3f;
    int compared = 0;
    for (const char* isa : texbake::isa::kBuildNames) {
        const EncodeKernels* k = encodeKernelsFor(isa);
        if (!k) continue;
        INFO(std::string(isa));
        std::vector<uint16_t> got(x.size());
        k->half(x.data(), bg, hit.data(), x.size(), got.data());
        size_t wrong = 0;
        auto saturated = [](float v) { return std::isfinite(v) ? std::min(std::max(v, -65504.0f), 65504.0f) : v; };
        for (size_t i = 0; i < x.size(); ++i) wrong += got[i] != Imath::half(saturated(hit[i] ? x[i] : bg)).bits();
        CHECK(wrong == 0);
        ++compared;
    }
    CHECK(compared >= 1);
    MESSAGE(x.size() << " values on " << compared << " instruction sets");
}

// The range loop behind --stats and the clipping warning: the smallest and
// largest finite value (−0 below +0, so the result does not depend on the
// order the values come in) and the counts, against that definition written
// out here one value at a time; a run split into pieces (as row runs are)
// gives the whole run's result; and the order keys order every float class.
TEST_CASE("the value-range loops give the one-value-at-a-time range on every instruction set, -0 below +0") {
    std::mt19937_64 rng(31);
    std::uniform_real_distribution<float> unit(-2, 3);
    std::vector<float> x;
    for (int i = 0; i < 3000; ++i) x.push_back(i % 7 == 0 ? unit(rng) * 1e-39f : unit(rng));
    for (float v : {-0.0f, 0.0f, -0.0f, 1.0f, 0.0f, -1e-45f, 1e-45f, 3.4e38f, -3.4e38f, INFINITY, -INFINITY, NAN,
                    -NAN, 1.0000001f, -1e-30f})
        x.push_back(v);
    std::shuffle(x.begin(), x.end(), rng);
    std::vector<uint8_t> hit(x.size());
    for (size_t i = 0; i < x.size(); ++i) hit[i] = i % 11 != 0;
    auto less = [](float a, float b) { return a < b || (a == b && std::signbit(a) && !std::signbit(b)); };
    int compared = 0;
    for (float bg : {0.25f, -0.0f, NAN, 7.0f})
        for (const char* isa : texbake::isa::kBuildNames) {
            const EncodeKernels* k = encodeKernelsFor(isa);
            if (!k) continue;
            INFO(std::string(isa) << ", background " << bg);
            for (size_t piece : {x.size(), size_t(64), size_t(7)}) {
                RangeKeys r;
                for (size_t i0 = 0; i0 < x.size(); i0 += piece)
                    k->range(x.data() + i0, bg, hit.data() + i0, std::min(piece, x.size() - i0), r);
                bool any = false;
                float lo = 0, hi = 0;
                uint64_t below = 0, above = 0, bad = 0;
                for (size_t i = 0; i < x.size(); ++i) {
                    const float v = hit[i] ? x[i] : bg;
                    if (!std::isfinite(v)) {
                        ++bad;
                        continue;
                    }
                    below += v < 0;
                    above += v > 1;
                    if (!any || less(v, lo)) lo = v;
                    if (!any || less(hi, v)) hi = v;
                    any = true;
                }
                REQUIRE(any);
                REQUIRE(r.lo <= r.hi);
                const float gotLo = fromOrderKey(r.lo), gotHi = fromOrderKey(r.hi);
                CHECK(std::memcmp(&gotLo, &lo, 4) == 0);
                CHECK(std::memcmp(&gotHi, &hi, 4) == 0);
                CHECK(r.below == below);
                CHECK(r.above == above);
                CHECK(r.nonFinite == bad);
            }
            ++compared;
        }
    CHECK(compared >= 4);
    // The keys order the float classes as the numbers are ordered, −0 before +0.
    const float ordered[] = {-INFINITY, -3.4e38f, -1.0f, -1e-30f, -1e-45f, -0.0f, 0.0f, 1e-45f, 1e-30f, 1.0f,
                             3.4e38f, INFINITY};
    for (size_t i = 0; i + 1 < std::size(ordered); ++i) CHECK(orderKey(ordered[i]) < orderKey(ordered[i + 1]));
    for (float v : ordered) {
        const float back = fromOrderKey(orderKey(v));
        CHECK(std::memcmp(&back, &v, 4) == 0);
    }
}

TEST_CASE("the solid mapping's transform loops give Transform's bits on every instruction set") {
    // Expected: Transform::applyPoint / applyVector (and finiteOr0 for the
    // differentials), element by element, with a rotated, scaled and
    // translated matrix; points from 1e-300 to 1e300 (products overflow to
    // ±inf, which the differentials turn into 0), NaN, negative zeros.
    const Transform m = Transform::translate({0.25, -3, 7}) * Transform::rotate(30, {1, 1, 0.5}) *
                        Transform::scale({3, 0.5, 1e-3});
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> unit(-1, 1), expo(-300, 300);
    const size_t n = 1031;
    std::vector<double> x(n), y(n), z(n);
    std::vector<float> dx(n), dy(n), dz(n);
    for (size_t i = 0; i < n; ++i) {
        const double s = i % 5 == 0 ? std::pow(10.0, expo(rng)) : 10;
        x[i] = unit(rng) * s, y[i] = unit(rng) * s, z[i] = unit(rng) * s;
        dx[i] = float(unit(rng) * (i % 7 == 0 ? 3e38 : 1)), dy[i] = float(unit(rng)), dz[i] = float(unit(rng));
    }
    x[3] = NAN, y[4] = -0.0, z[5] = INFINITY, dx[6] = NAN, dy[7] = -0.0f;
    int compared = 0;
    for (const char* isa : texbake::isa::kBuildNames) {
        const MappingKernels* k = mappingKernelsFor(isa);
        if (!k) continue;
        INFO(std::string(isa));
        std::vector<double> qx(n), qy(n), qz(n);
        std::vector<float> ox(n), oy(n), oz(n);
        k->points(m.m.data(), x.data(), y.data(), z.data(), n, qx.data(), qy.data(), qz.data());
        k->vectors(m.m.data(), dx.data(), dy.data(), dz.data(), n, ox.data(), oy.data(), oz.data());
        size_t wrong = 0;
        auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
        for (size_t i = 0; i < n; ++i) {
            const Vec3 q = m.applyPoint({x[i], y[i], z[i]}), v = m.applyVector({dx[i], dy[i], dz[i]});
            wrong += !same(q.x, qx[i]) || !same(q.y, qy[i]) || !same(q.z, qz[i]);
            wrong += !same(finiteOr0(v.x), ox[i]) || !same(finiteOr0(v.y), oy[i]) || !same(finiteOr0(v.z), oz[i]);
        }
        CHECK(wrong == 0);
        ++compared;
    }
    CHECK(compared >= 1);
}

TEST_CASE("the spherical and cylindrical mapping loops: the same bits on every instruction set, libm's angles") {
    // Expected, independently of the loops: the angles from long double
    // atan2l, rounded to float (the loops' polynomial atan2 is within 2.2
    // double ulps, so after rounding to float at most one float step off —
    // and the same bits on every instruction set, compared with SSE2's);
    // the derivatives from the documented formulas written out here in
    // double; s NaN exactly where a sample is not finite or on the axis (the
    // caller's samples); the cylinder's zeros there and one period on its axis.
    const Transform m = Transform::translate({0.1, -0.2, 0.3}) * Transform::rotate(25, {1, 2, 0.5}) *
                        Transform::scale({1.5, 0.75, 2});
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> unit(-1, 1);
    const size_t n = 4099;
    std::vector<double> x(n), y(n), z(n);
    std::vector<float> ax(n), ay(n), az(n), bx(n), by(n), bz(n);
    for (size_t i = 0; i < n; ++i) {
        x[i] = unit(rng), y[i] = unit(rng), z[i] = unit(rng);
        if (i % 11 == 0) y[i] = 1e-9 * unit(rng);  // near the seam and the axis
        ax[i] = float(1e-3 * unit(rng)), ay[i] = float(1e-3 * unit(rng)), az[i] = float(1e-3 * unit(rng));
        bx[i] = float(1e-3 * unit(rng)), by[i] = float(1e-3 * unit(rng)), bz[i] = float(1e-3 * unit(rng));
    }
    // Samples the loops leave: not finite (on the axis: below, untransformed).
    x[1] = NAN, y[2] = INFINITY, ax[3] = NAN, bz[4] = -INFINITY;
    auto bits = [](float v) {
        uint32_t u;
        std::memcpy(&u, &v, 4);
        return u;
    };
    constexpr long double kPiL = 3.141592653589793238462643383279502884L;
    std::vector<std::vector<float>> first;
    int compared = 0;
    for (const char* isa : texbake::isa::kBuildNames) {
        const MappingKernels* k = mappingKernelsFor(isa);
        if (!k) continue;
        INFO(std::string(isa));
        for (int kind = 0; kind < 3; ++kind) {  // pbrt spherical, latlong spherical, cylindrical
            INFO("kind " << kind);
            std::vector<float> s(n), t(n), dsdx(n), dsdy(n), dtdx(n), dtdy(n);
            if (kind < 2)
                k->spherical(m.m.data(), x.data(), y.data(), z.data(), ax.data(), ay.data(), az.data(), bx.data(),
                             by.data(), bz.data(), n, kind, s.data(), t.data(), dsdx.data(), dsdy.data(), dtdx.data(),
                             dtdy.data());
            else
                k->cylindrical(m.m.data(), x.data(), y.data(), z.data(), ax.data(), ay.data(), az.data(),
                               bx.data(), by.data(), bz.data(), n, s.data(), t.data(), dsdx.data(), dsdy.data(),
                               dtdx.data(), dtdy.data());
            size_t angleOff = 0, derivOff = 0, specialOff = 0, regular = 0;
            for (size_t i = 0; i < n; ++i) {
                const Vec3 q = m.applyPoint({x[i], y[i], z[i]});
                const Vec3 dx = m.applyVector({ax[i], ay[i], az[i]}), dy = m.applyVector({bx[i], by[i], bz[i]});
                const bool finite = std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) &&
                                    isFinite(dx) && isFinite(dy);
                const double rho2 = q.x * q.x + q.y * q.y;
                auto near = [&](float got, long double want) {
                    const float w = float(want);
                    return got == w || std::nextafter(got, w) == w;
                };
                auto period = [](double d) { return std::isfinite(d) ? float(std::clamp(d, -1.0, 1.0)) : 1.0f; };
                if (kind < 2) {
                    const bool special = !finite || !(rho2 > 0);
                    specialOff += special != std::isnan(s[i]);
                    if (special) continue;
                    ++regular;
                    const double rho = std::sqrt(rho2), r2 = rho2 + q.z * q.z;
                    const long double theta = atan2l(rho, q.z) / kPiL;
                    long double phi = atan2l(q.y, q.x);
                    if (phi < 0) phi += 2 * kPiL;
                    phi /= 2 * kPiL;
                    auto dTheta = [&](const Vec3& d) {
                        return finiteOr0((q.z * ((q.x * d.x + q.y * d.y) / rho) - rho * d.z) / r2 *
                                         (1 / 3.14159265358979323846));
                    };
                    auto dPhi = [&](const Vec3& d) {
                        return period((q.x * d.y - q.y * d.x) / rho2 * (1 / (2 * 3.14159265358979323846)));
                    };
                    const float wdsdx = kind ? dPhi(dx) : dTheta(dx), wdsdy = kind ? dPhi(dy) : dTheta(dy);
                    const float wdtdx = kind ? -dTheta(dx) : dPhi(dx), wdtdy = kind ? -dTheta(dy) : dPhi(dy);
                    angleOff += kind ? !near(s[i], phi) || !near(t[i], 1 - (long double)float(theta))
                                     : !near(s[i], theta) || !near(t[i], phi);
                    derivOff += bits(dsdx[i]) != bits(wdsdx) || bits(dsdy[i]) != bits(wdsdy) ||
                                bits(dtdx[i]) != bits(wdtdx) || bits(dtdy[i]) != bits(wdtdy);
                } else if (!finite) {
                    specialOff += s[i] != 0 || t[i] != 0 || dsdx[i] != 0 || dsdy[i] != 0 || dtdx[i] != 0 ||
                                  dtdy[i] != 0;
                } else {
                    ++regular;
                    const long double ang = (kPiL + atan2l(q.y, q.x)) / (2 * kPiL);
                    auto dAng = [&](const Vec3& d) {
                        return period(rho2 > 0 ? (q.x * d.y - q.y * d.x) / rho2 * (1 / (2 * 3.14159265358979323846))
                                               : HUGE_VAL);
                    };
                    angleOff += !near(s[i], ang) || t[i] != float(q.z);
                    derivOff += bits(dsdx[i]) != bits(dAng(dx)) || bits(dsdy[i]) != bits(dAng(dy)) ||
                                dtdx[i] != float(dx.z) || dtdy[i] != float(dy.z);
                }
            }
            CHECK(regular > n - 20);
            CHECK(angleOff == 0);
            CHECK(derivOff == 0);
            CHECK(specialOff == 0);
            // On the axis (identity transform): the sphere's loop leaves the
            // samples (s NaN); the cylinder's angle derivatives are one period.
            {
                const double id[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
                const double px[2] = {0, -0.0}, py[2] = {0, 0}, pz[2] = {0.5, -2};
                const float d1[2] = {1e-3f, -2e-3f}, d0[2] = {0, 0};
                float o[6][2];
                if (kind < 2) {
                    k->spherical(id, px, py, pz, d1, d0, d1, d0, d1, d0, 2, kind, o[0], o[1], o[2], o[3], o[4], o[5]);
                    CHECK(std::isnan(o[0][0]));
                    CHECK(std::isnan(o[0][1]));
                } else {
                    k->cylindrical(id, px, py, pz, d1, d0, d1, d0, d1, d0, 2, o[0], o[1], o[2], o[3], o[4], o[5]);
                    for (int j = 0; j < 2; ++j) {
                        CHECK(o[2][j] == 1);
                        CHECK(o[3][j] == 1);
                        CHECK(o[1][j] == float(pz[j]));
                        CHECK(o[4][j] == d1[j]);
                    }
                }
            }
            // Every instruction set: SSE2's bits.
            std::vector<float> all;
            for (auto* v : {&s, &t, &dsdx, &dsdy, &dtdx, &dtdy}) all.insert(all.end(), v->begin(), v->end());
            if (int(first.size()) <= kind) {
                first.push_back(all);
            } else {
                size_t differ = 0;
                for (size_t j = 0; j < all.size(); ++j) differ += bits(all[j]) != bits(first[size_t(kind)][j]);
                CHECK(differ == 0);
            }
        }
        ++compared;
    }
    CHECK(compared >= 1);
}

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

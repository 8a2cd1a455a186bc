// The noise kernels (src/noise/kernels*.inc) on every instruction set against
// the scalar path and pbrt's FBm, bit for bit.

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

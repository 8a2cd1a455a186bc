// 8-octave fbm over a 2048² grid: texbake's batch path, texbake's scalar
// per-sample baseline (the straightforward pbrt-style loop, kept only as a
// baseline), and libnoise's Perlin module (Debian's libnoise-dev), on the
// same grid, the same octave count and lacunarity, in one run, one thread.
// Prints the median of several runs and the ratios.
//
//   ./build/bench/texbake_bench_noise [--size N] [--runs R]

#include <libnoise/noise.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "harness.h"
#include "texbake/bake.h"
#include "texbake/graph.h"
#include "noise/noise.h"
#include "texbake/version.h"

namespace {

volatile float sink;

}  // namespace

int main(int argc, char** argv) {
    using texbake::bench::median;
    using texbake::bench::timeIt;
    int size = 2048, runs = 5;
    texbake::bench::parseCommandLine(argc, argv, "[--size N] [--runs R]",
                                     {texbake::bench::positiveOption("--size", size),
                                      texbake::bench::positiveOption("--runs", runs)});
    const double samples = double(size) * size;
    // Texture space: (4u, 4v, 0.37) over the unit square — a 4×4-cell window.
    const double scale = 4, z = 0.37;

    // texbake, the real bake path: graph → program → batches → float image.
    std::string graph = R"({"version": 1, "resolution": [)" + std::to_string(size) + "," + std::to_string(size) +
                        R"(], "nodes": {"f": {"type": "fbm", "octaves": 8, "roughness": 0.5, "aamode": "none",
          "mapping": {"type": "mapping", "kind": "solid", "transform": [{"scale": 4}, {"translate": [0, 0, 0.37]}]}}},
          "outputs": [{"node": "f", "file": "f.exr", "dtype": "float"}]})";
    auto cg = texbake::compile(texbake::Graph::parse(graph, "bench", "."));
    double tBatch, tBatch2;
    texbake::bench::bakeMedians(*cg, 2, runs, tBatch, tBatch2);

    // texbake's scalar baseline: one sample at a time, octave by octave.
    const texbake::NoiseLattice& lattice = texbake::noiseLattice(0, texbake::NoiseVariant::Perlin);
    double tScalar = timeIt(runs, [&] {
        float acc = 0;
        for (int j = 0; j < size; ++j)
            for (int i = 0; i < size; ++i) {
                double x = scale * (i + 0.5) / size, y = scale * (1 - (j + 0.5) / size);
                double lambda = 1;
                float o = 1, sum = 0;
                for (int k = 0; k < 8; ++k) {
                    sum += o * texbake::noise(lattice, lambda * x, lambda * y, lambda * z);
                    lambda *= 1.99;
                    o *= 0.5f;
                }
                acc += sum;
            }
        sink = acc;
    });

    // texbake's batch fbm kernel on the same points, one row at a time (the
    // coordinates computed per row as the libnoise loop computes them per call).
    auto kernelRows = [&](int j0, int j1, float& acc) {
        std::vector<double> X(size), Y(size), Z(size, z);
        std::vector<float> out(size);
        for (int j = j0; j < j1; ++j) {
            for (int i = 0; i < size; ++i) {
                X[i] = scale * (i + 0.5) / size;
                Y[i] = scale * (1 - (j + 0.5) / size);
            }
            texbake::fbm(lattice, X.data(), Y.data(), Z.data(), out.data(), size_t(size), 8, 1.99, 0.5f);
            acc += out[j % size];
        }
    };
    double tKernel = timeIt(runs, [&] {
        float acc = 0;
        kernelRows(0, size, acc);
        sink = acc;
    });

    // The same kernel on 2 threads, each its half of the rows: does the
    // kernel itself scale, apart from the bake around it?
    double tKernel2 = timeIt(runs, [&] {
        float a = 0, b = 0;
        std::thread other([&] { kernelRows(size / 2, size, b); });
        kernelRows(0, size / 2, a);
        other.join();
        sink = a + b;
    });

    // libnoise's Perlin module with the same octaves, lacunarity and persistence.
    noise::module::Perlin perlin;
    perlin.SetOctaveCount(8);
    perlin.SetFrequency(1.0);
    perlin.SetLacunarity(1.99);
    perlin.SetPersistence(0.5);
    double tLibnoise = timeIt(runs, [&] {
        double acc = 0;
        for (int j = 0; j < size; ++j)
            for (int i = 0; i < size; ++i)
                acc += perlin.GetValue(scale * (i + 0.5) / size, scale * (1 - (j + 0.5) / size), z);
        sink = float(acc);
    });

    auto ns = [&](double t) { return t * 1e9 / samples; };
    std::printf("8-octave fbm, %dx%d grid, 1 thread unless marked, median of %d runs\n\n", size, size, runs);
    std::printf("%-44s %10s %14s %10s\n", "implementation", "ns/sample", "samples/s", "vs libnoise");
    std::printf("%-44s %10.1f %14.3g %9.2fx\n", "libnoise Perlin module (8 octaves)", ns(tLibnoise), samples / tLibnoise, 1.0);
    std::printf("%-44s %10.1f %14.3g %9.2fx\n", "texbake scalar per-sample baseline", ns(tScalar), samples / tScalar,
                tLibnoise / tScalar);
    std::printf("%-44s %10.1f %14.3g %9.2fx\n", "texbake fbm kernel (texbake::fbm, rows)", ns(tKernel),
                samples / tKernel, tLibnoise / tKernel);
    std::printf("%-44s %10.1f %14.3g %9.2fx\n", "texbake fbm kernel, 2 threads (wall time)", ns(tKernel2),
                samples / tKernel2, tLibnoise / tKernel2);
    std::printf("%-44s %10.1f %14.3g %9.2fx\n", "texbake render path (whole bake, fbm node)", ns(tBatch),
                samples / tBatch, tLibnoise / tBatch);
    std::printf("%-44s %10.1f %14.3g %9.2fx\n", "texbake render path, 2 threads (wall time)", ns(tBatch2),
                samples / tBatch2, tLibnoise / tBatch2);
    std::printf("\n2 threads vs 1: kernel %.2fx, render path %.2fx\n", tKernel / tKernel2, tBatch / tBatch2);
    std::printf("render path / kernel, 1 thread: %.2fx the kernel's time per sample\n", tBatch / tKernel);
    std::printf("texbake vs its scalar baseline: kernel %.2fx, render path %.2fx\n", tScalar / tKernel,
                tScalar / tBatch);
    std::printf("instruction set: %s\n", texbake::isaName());
    return 0;
}

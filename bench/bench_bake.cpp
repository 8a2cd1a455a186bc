// A whole 2048² bake of every example graph (data/examples/*.json), on one
// thread and on all threads, in one run: the render path end to end (scene,
// mappings, program, encode to the output dtype; not the file write). Prints
// the medians and the multi-thread speed-up.
//
//   ./build/bench/texbake_bench_bake [--size N] [--runs R] [--threads T] [FOLDER]

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "harness.h"
#include "texbake/bake.h"
#include "texbake/graph.h"
#include "texbake/version.h"

int main(int argc, char** argv) {
    int size = 2048, runs = 3, threads = int(std::max(1u, std::thread::hardware_concurrency()));
    std::string folder = TEXBAKE_EXAMPLES_DIR;
    texbake::bench::parseCommandLine(argc, argv, "[--size N] [--runs R] [--threads T] [FOLDER of graphs]",
                                     {texbake::bench::positiveOption("--size", size),
                                      texbake::bench::positiveOption("--runs", runs),
                                      texbake::bench::positiveOption("--threads", threads)},
                                     &folder);
    const std::filesystem::path dir = folder;
    std::error_code ec;
    std::vector<std::filesystem::path> graphs;
    for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
        if (it->path().extension() == ".json") graphs.push_back(it->path());
    if (ec || graphs.empty()) {
        std::fprintf(stderr, "%s: %s: %s\n", argv[0], folder.c_str(),
                     ec ? ec.message().c_str() : "no .json graphs in this folder");
        return 2;
    }
    std::sort(graphs.begin(), graphs.end());

    std::printf("whole %dx%d bakes of %s, evaluate + encode (no file write), median of %d runs, %s\n\n", size,
                size, dir.filename().c_str(), runs, texbake::isaName());
    std::printf("%-30s %11s %11s %12s %9s\n", "example", "1 thread", std::to_string(threads).append(" threads").c_str(),
                "ns/sample(1)", "speed-up");
    double sum1 = 0, sumN = 0;
    std::vector<double> ups;
    for (auto& path : graphs) {
        std::unique_ptr<texbake::CompiledGraph> cg;
        try {
            cg = texbake::compile(texbake::Graph::load(path));
        } catch (const std::exception& e) {  // texbake's one-line message, which names the file
            std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
            return 2;
        }
        cg->scene.width = cg->scene.height = size;
        double t1, tN;
        texbake::bench::bakeMedians(*cg, threads, runs, t1, tN);
        sum1 += t1;
        sumN += tN;
        ups.push_back(t1 / tN);
        std::printf("%-30s %9.1f ms %9.1f ms %12.1f %8.2fx\n", path.stem().c_str(), t1 * 1e3, tN * 1e3,
                    t1 * 1e9 / (double(size) * size), t1 / tN);
    }
    std::printf("%-30s %9.1f ms %9.1f ms %12s %8.2fx\n", "all examples", sum1 * 1e3, sumN * 1e3, "", sum1 / sumN);
    std::printf("\nspeed-up with %d threads: total %.2fx, median over examples %.2fx, lowest %.2fx\n", threads,
                sum1 / sumN, texbake::bench::median(ups), *std::min_element(ups.begin(), ups.end()));
    return 0;
}

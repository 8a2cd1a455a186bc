#!/usr/bin/env bash
# Builds the libFuzzer target (clang, with ASan + UBSan) in build-asan/ (as
# scripts/sanitize.sh configures it) and
# fuzzes graph parsing, validation and a tiny render for SECONDS (default 60),
# from the example graphs and the bad-input seeds. Any crash, hang (10 s per
# input) or sanitizer report fails; the input is left as crash-*/timeout-*.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
if [ ! -f build-asan/build.ninja ]; then
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
        -DTEXBAKE_SANITIZE=ON -DTEXBAKE_FUZZ=ON -DTEXBAKE_BUILD_BENCH=OFF >/dev/null
fi
cmake --build build-asan --parallel --target texbake_fuzz_graph
mkdir -p build-asan/corpus
export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
./build-asan/tests/fuzz/texbake_fuzz_graph -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 \
  -artifact_prefix=build-asan/ -print_final_stats=1 \
  build-asan/corpus tests/fuzz/seeds data/examples data/bench

#!/usr/bin/env bash
# Builds everything with AddressSanitizer + UndefinedBehaviorSanitizer into
# build-asan/ and runs the whole test suite there.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -f build-asan/build.ninja ]; then
  compiler=${CXX:-$(command -v clang++ || command -v g++)}
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTEXBAKE_SANITIZE=ON \
        -DTEXBAKE_BUILD_BENCH=OFF -DCMAKE_CXX_COMPILER="$compiler" >/dev/null
fi
cmake --build build-asan --parallel
# Leaks in the uninstrumented system libraries are not ours to fix.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir build-asan --output-on-failure --parallel "$(nproc)"

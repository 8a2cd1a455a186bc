#!/usr/bin/env bash
# Builds everything with AddressSanitizer + UndefinedBehaviorSanitizer into
# build-asan/ and runs the whole test suite there. With clang the same build
# also carries the fuzzer's coverage instrumentation and its target, so
# scripts/fuzz.sh needs no second sanitizer build.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -f build-asan/build.ninja ]; then
  compiler=${CXX:-$(command -v clang++ || command -v g++)}
  fuzz=OFF
  case "$compiler" in *clang*) fuzz=ON;; esac
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTEXBAKE_SANITIZE=ON -DTEXBAKE_FUZZ=$fuzz \
        -DTEXBAKE_BUILD_BENCH=OFF -DCMAKE_CXX_COMPILER="$compiler" >/dev/null
fi
cmake --build build-asan --parallel
# Leaks in the uninstrumented system libraries are not ours to fix.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# The docs' shell blocks are left to the Release suite (scripts/test.sh runs
# them): under the sanitizers they bake every example at full size for ~10
# minutes and reach no code the in-process CLI tests and the golden images
# do not reach here.
ctest --test-dir build-asan --output-on-failure --parallel "$(nproc)" -E '^docs: every shell block'
# The whole magnitude sweep (the suite bakes a sample of it): 34,368 bakes,
# about 30 s in Release, 2 minutes here.
TEXBAKE_SWEEP=full ./build-asan/tests/texbake_tests -tc='sweep: every node with a mapping*' --no-version


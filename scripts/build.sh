#!/usr/bin/env bash
# Configures (once) and builds texbake and its tests into build/.
set -euo pipefail
cd "$(dirname "$0")/.."
# clang 14 vectorises the noise kernels' table gathers, g++ 12 mostly does
# not (docs/performance.md); either builds texbake.
if [ ! -f build/build.ninja ]; then
  compiler=${CXX:-$(command -v clang++ || command -v g++)}
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER="$compiler" >/dev/null
fi
cmake --build build --parallel

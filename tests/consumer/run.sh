#!/usr/bin/env bash
# Installs the built texbake into a temporary prefix, builds the consumer
# project against that prefix only, and runs it.
# usage: run.sh BUILD_DIR SOURCE_DIR CXX_COMPILER [FLAGS]
# (FLAGS: the sanitizer flags the library was built with, which its users'
# programs must be linked with too.)
set -euo pipefail
build=$1 src=$2 cxx=$3 flags=${4:-}
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix/usr" >/dev/null
test -f "$prefix/usr/lib/cmake/texbake/texbakeConfig.cmake" || test -f "$prefix/usr/lib/x86_64-linux-gnu/cmake/texbake/texbakeConfig.cmake"
# Every installed header compiles on its own against the installed prefix:
# none needs one of texbake's internal headers (src/), which are not installed.
n=0
for h in "$prefix"/usr/include/texbake/*.h; do
  echo "#include \"texbake/$(basename "$h")\"" | "$cxx" -std=c++17 -fsyntax-only -I"$prefix/usr/include" -x c++ - ||
    { echo "installed header $(basename "$h") does not compile alone"; exit 1; }
  n=$((n + 1))
done
echo "$n installed headers compile alone: $(cd "$prefix/usr/include/texbake" && echo *.h)"
cmake -S "$src/tests/consumer" -B "$prefix/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$prefix/usr" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_CXX_COMPILER="$cxx" \
      -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" >/dev/null
cmake --build "$prefix/build" >/dev/null
"$prefix/build/consumer"
"$prefix/usr/bin/texbake" --version

#!/usr/bin/env bash
# Installs the built texbake into a temporary prefix, builds the consumer
# project against that prefix only, and runs it.
# usage: run.sh BUILD_DIR SOURCE_DIR CXX_COMPILER [FLAGS [TOOLCHAIN_FILE ARM64_ROOT]]
# (FLAGS: the sanitizer flags the library was built with, which its users'
# programs must be linked with too; TOOLCHAIN_FILE and ARM64_ROOT: a cross
# build's, with which the consumer is built too.)
set -euo pipefail
build=$1 src=$2 cxx=$3 flags=${4:-} toolchain=${5:-} arm64root=${6:-}
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix/usr" >/dev/null
config=$({ ls "$prefix"/usr/lib/cmake/texbake/texbakeConfig.cmake "$prefix"/usr/lib/*/cmake/texbake/texbakeConfig.cmake 2>/dev/null || true; } | head -n 1)
test -n "$config"
# Every installed header compiles against the installed prefix alone: none
# needs one of texbake's internal headers (src/), which are not installed.
headers=$(cd "$prefix/usr/include" && ls texbake/*.h)
target=()
[ -n "$toolchain" ] && target=(--target=aarch64-linux-gnu --sysroot="$arm64root")
for h in $headers; do echo "#include \"$h\""; done | "$cxx" "${target[@]}" -std=c++17 -fsyntax-only -I"$prefix/usr/include" -x c++ - ||
  { echo "the installed headers do not compile against the installed prefix alone"; exit 1; }
echo "installed headers compile against the prefix alone:" $headers
cmake -S "$src/tests/consumer" -B "$prefix/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$prefix/usr" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_CXX_COMPILER="$cxx" \
      -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" \
      ${toolchain:+-DCMAKE_TOOLCHAIN_FILE="$toolchain" -DTEXBAKE_ARM64_ROOT="$arm64root" -Dtexbake_DIR="$(dirname "$config")"} >/dev/null
cmake --build "$prefix/build" >/dev/null
"$prefix/build/consumer"
"$prefix/usr/bin/texbake" --version

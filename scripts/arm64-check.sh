#!/usr/bin/env bash
# Builds texbake for aarch64 (Debian 12 arm64) on this x86-64 machine and runs
# the whole CTest suite under emulation (qemu-aarch64), then compares every
# example and bench scene it bakes with the x86-64 build's bytes.
#   scripts/arm64-check.sh [X86_TEXBAKE]   (default: build/texbake)
# Run as root (it installs packages, mounts binfmt_misc and makes the root).
# The arm64 root (mmdebstrap: the -dev packages of install-deps.sh for arm64)
# is kept in $TEXBAKE_ARM64_DIR (default /var/tmp/texbake-arm64) and made
# again only when its package list changes: ~2-5 min the first time. Debian's
# arm64 -dev packages cannot be installed beside the amd64 ones (multiarch
# would remove the host's), hence a separate root used as the sysroot.
set -euo pipefail
cd "$(dirname "$0")/.."
x86=${1:-build/texbake}
start=$(date +%s)
dir=${TEXBAKE_ARM64_DIR:-/var/tmp/texbake-arm64}
root=$dir/root
build=$PWD/build-arm64  # in the checkout: a build tree belongs to one source folder

bash scripts/install-deps.sh --arm64

# binfmt_misc, so that an aarch64 program started by a test (texbake by the
# docs blocks, by the Python tests) runs under qemu like the test itself.
if [ ! -e /proc/sys/fs/binfmt_misc/register ]; then
  mount -t binfmt_misc binfmt_misc /proc/sys/fs/binfmt_misc
fi
[ -e /proc/sys/fs/binfmt_misc/qemu-aarch64 ] || update-binfmts --enable qemu-aarch64
arch-test arm64 >/dev/null || { echo "arm64-check: this machine cannot run arm64 programs (arch-test arm64)"; exit 1; }

# The root: the arm64 packages texbake builds and tests against.
packages="libopenimageio-dev,openimageio-tools,libcli11-dev,nlohmann-json3-dev,doctest-dev,libpng-dev,libopenexr-dev"
packages+=",libcpp-httplib-dev,libstdc++-12-dev,libgcc-12-dev,libc6-dev,fonts-dejavu-core"
packages+=",python3,python3-dev,pybind11-dev,python3-numpy,python3-openimageio,python3-selenium"
if [ "$(cat "$dir/packages" 2>/dev/null)" != "$packages" ]; then
  if [ -x "$root/usr/bin/apt-get" ]; then
    echo "arm64-check: installing the new packages into the arm64 root in $root"
    chroot "$root" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive chroot "$root" apt-get install -y -qq --no-install-recommends ${packages//,/ } >/dev/null
  else
    echo "arm64-check: making the arm64 root in $root"
    rm -rf "$root"
    mkdir -p "$dir"
    mmdebstrap --quiet --arch=arm64 --variant=apt --include="$packages" bookworm "$root"
  fi
  # Absolute links (libm.so -> /lib/aarch64-linux-gnu/libm.so.6, Debian's
  # alternatives through /etc/alternatives) would send the cross linker to
  # the host's files: make each relative, resolved inside the root.
  /usr/bin/python3 scripts/relative-links.py "$root"
  echo "$packages" > "$dir/packages"
fi
echo "arm64-check: root ready ($(du -sh "$root" | cut -f1)), $(($(date +%s) - start)) s"

# The Python tests run the root's python3 under qemu (QEMU_LD_PREFIX: every
# emulated program, and those it starts, finds the root's libraries and
# files first).
export QEMU_LD_PREFIX=$root
export TEXBAKE_EMULATED=qemu-aarch64  # the one test that cannot hold under emulation skips (an RSS bound)
python=$dir/python3
printf '#!/bin/sh\nPYTHONHOME=/usr exec /usr/bin/qemu-aarch64-static -L %s %s/usr/bin/python3.11 "$@"\n' "$root" "$root" > "$python"
chmod +x "$python"

cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_TOOLCHAIN_FILE="$PWD/cmake/aarch64-linux-gnu.cmake" \
      -DTEXBAKE_ARM64_ROOT="$root" -DPython_EXECUTABLE="$python" -DPython_INCLUDE_DIR="$root/usr/include/python3.11" \
      -DTEXBAKE_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" --parallel
built=$(date +%s)
echo "arm64-check: built in $((built - start)) s"
file "$build/texbake" | sed 's/, BuildID[^,]*//'
echo "uname -m under emulation: $(qemu-aarch64-static -L "$root" "$root/usr/bin/uname" -m)"
"$build/texbake" --version

# The whole suite, each test under qemu-aarch64.
TEXBAKE_PYTHON=$python ctest --test-dir "$build" --parallel 2 --output-on-failure --timeout 900 | tail -n 40

# The same bits as x86-64: every example and bench scene, byte for byte.
n=0 differ=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export SOURCE_DATE_EPOCH=0
for g in data/examples/*.json data/bench/*.json; do
  rm -rf "$tmp/a" "$tmp/x"
  "$build/texbake" render "$g" --outdir "$tmp/a" -q
  "$x86" render "$g" --outdir "$tmp/x" -q
  for f in "$tmp"/x/*; do
    n=$((n + 1))
    cmp -s "$f" "$tmp/a/$(basename "$f")" || { differ=$((differ + 1)); echo "arm64-check: $g: $(basename "$f") differs from x86-64's"; }
  done
done
echo "arm64-check: $n files of $(ls data/examples/*.json data/bench/*.json | wc -l) scenes baked on aarch64 and x86-64, $differ differ"
echo "arm64-check: $(($(date +%s) - start)) s in all"
[ "$differ" -eq 0 ]

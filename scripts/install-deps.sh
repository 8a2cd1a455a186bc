#!/usr/bin/env bash
# Installs the Debian 12 packages texbake builds and tests with, if any are
# missing. Run as root (or with sudo). Installs nothing that is already there.
# The list is checked on a clean Debian 12 root by scripts/fresh-machine-check.sh,
# not against a developer's machine (which may have more installed).
set -euo pipefail
packages=(cmake ninja-build g++ clang pkg-config
          libopenimageio-dev libcli11-dev nlohmann-json3-dev doctest-dev
          libpng-dev           # PNG read and written directly (src/io/png.cpp)
          libopenexr-dev       # OpenEXR likewise (src/io/exr.cpp)
          # Debian 12's OpenImageIOTargets.cmake checks that /usr/bin/iconvert,
          # oiiotool, maketx, ... exist, and libopenimageio-dev does not pull in
          # the package that has them: without it find_package(OpenImageIO) fails.
          openimageio-tools
          fonts-dejavu-core    # the caption font of `texbake sheet`
          libnoise-dev         # the peer of build/bench/texbake_bench_noise only
          python3 python3-dev pybind11-dev python3-numpy  # the Python module (python/)
          python3-openimageio  # its tests' independent EXR reader only
          libcpp-httplib-dev   # texbake serve's HTTP server
          chromium chromium-driver python3-selenium)  # the serve page's browser tests only
# scripts/arm64-check.sh (CI's aarch64 build and test under emulation) also
# needs the cross compiler's binutils and libraries, qemu and mmdebstrap.
if [ "${1:-}" = "--arm64" ]; then
  packages=(mmdebstrap arch-test qemu-user qemu-user-static binfmt-support g++-aarch64-linux-gnu file)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

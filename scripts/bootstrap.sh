#!/usr/bin/env bash
# A fresh machine to baked examples: installs what is missing, builds,
# installs texbake on PATH and its Python module where Debian's python3
# imports it (cmake --install, prefix /usr/local), and bakes
# every graph in data/examples/ into out/examples/ with the installed texbake.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO=sudo
$SUDO cmake --install build --prefix "${PREFIX:-/usr/local}" >/dev/null
echo "installed $(command -v texbake): $(texbake --version | head -1)"
# The Python module, for the interpreter it was built for (Debian's python3).
py=$(sed -n 's/^Python_EXECUTABLE:[A-Z]*=//p' build/CMakeCache.txt)
if [ -n "$py" ]; then
  echo "installed the Python module: $(cd / && "$py" -c 'import texbake; print(texbake.__file__, texbake.__version__)')"
fi
for g in data/examples/*.json; do
  texbake render "$g" --outdir out/examples
  echo "baked $g"
done
echo "images are in out/examples/"

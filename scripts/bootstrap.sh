#!/usr/bin/env bash
# A fresh machine to baked examples: installs what is missing, builds, and
# bakes every graph in data/examples/ into out/examples/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
mkdir -p out/examples
for g in data/examples/*.json; do
  ./build/texbake render "$g" --outdir out/examples
  echo "baked $g"
done
echo "images are in out/examples/"

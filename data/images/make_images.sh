#!/usr/bin/env bash
# Rebuilds the example images from the graphs in sources/ with texbake itself.
# globe.png: pbrt's spherical mapping gives s = θ/π (latitude) and t = φ/2π,
# so a sphere baked on its own (u, v) grid is transposed into place.
set -euo pipefail
cd "$(dirname "$0")"
tb=../../build/texbake
$tb render sources/checker.json
$tb render sources/globe.json
oiiotool globe_untransposed.png --transpose --flip -o globe.png
rm globe_untransposed.png

#!/usr/bin/env bash
# Rebuilds the example images from the graphs in sources/ with texbake itself.
# globe.png is a lat-long image: the sphere baked on its own (u, v) grid is
# one (u = longitude/2π across, north pole in the top row), read back by the
# spherical mapping's "layout": "latlong".
set -euo pipefail
cd "$(dirname "$0")"
tb=../../build/texbake
$tb render sources/checker.json --allow-any-path --quiet
$tb render sources/globe.json --allow-any-path --quiet

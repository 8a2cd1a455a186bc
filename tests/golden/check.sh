#!/usr/bin/env bash
# Golden-image regression, as OpenImageIO's testsuite does it: bake one
# example graph and compare every output with its golden image using
# texbake's own diff, at a small threshold.
#   check.sh TEXBAKE GRAPH GOLDEN_DIR WORK_DIR
set -euo pipefail
exe=$1 graph=$2 golden=$3 work=$4
name=$(basename "$graph" .json)
out="$work/$name"
rm -rf "$out"
mkdir -p "$out"
"$exe" render "$graph" --outdir "$out"
status=0
for f in "$out"/*; do
  g="$golden/$(basename "$f")"
  if [ ! -f "$g" ]; then echo "no golden image for $f (run tests/golden/update.sh)"; status=1; continue; fi
  # One 8-bit step anywhere is a warning; more than two steps in over 0.1% of pixels fails.
  "$exe" diff "$g" "$f" --warn 0.0040 --fail 0.0080 --failpercent 0.1 -q || rc=$?
  rc=${rc:-0}
  if [ "$rc" -ge 2 ]; then "$exe" diff "$g" "$f" --warn 0.0040 --fail 0.0080 --failpercent 0.1 || true; status=1; fi
  unset rc
done
exit $status

#!/usr/bin/env bash
# Re-bakes the golden images from data/examples/ with the current build.
# Only after a deliberate change of output, looked at image by image: the
# goldens catch unintended changes; they do not prove correctness (the
# analytic tests do).
set -euo pipefail
cd "$(dirname "$0")/../.."
for g in data/examples/*.json; do
  ./build/texbake render "$g" --outdir tests/golden
done

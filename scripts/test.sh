#!/usr/bin/env bash
# Builds and runs the whole test suite (the doctest cases in groups of up to
# thirty cases per CTest entry, the golden images, every documented command).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir build --output-on-failure --parallel "$(nproc)"

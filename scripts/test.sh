#!/usr/bin/env bash
# Builds and runs the whole test suite (each doctest case is one CTest test).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir build --output-on-failure --parallel "$(nproc)"

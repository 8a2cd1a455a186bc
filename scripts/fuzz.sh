#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, with ASan + UBSan) in build-asan/ (as
# scripts/sanitize.sh configures it) and runs each for SECONDS (default 60):
#   texbake_fuzz_graph  graph parsing, validation and a tiny render, from the
#                       example graphs and the bad-input seeds, with the
#                       dictionary tests/fuzz/graph.dict (numbers at float's
#                       and double's edges); a non-finite value in any output
#                       fails it, and so does an input that takes 2 s (the
#                       slowest seed takes about 0.1 s under the sanitizers);
#   texbake_fuzz_image  image files (PNG, JPEG, TIFF, EXR, HDR) through the
#                       image node's reading, pyramid and lookups, from small
#                       valid files of each format (baked here by texbake) and
#                       their truncations;
#   texbake_fuzz_pbrt   pbrt scene text through import-pbrt, compile and a
#                       tiny bake, from data/pbrt and tests/fuzz/pbrt-seeds.
# Any crash, hang (10 s per input; 2 s for graphs) or sanitizer report
# fails; the input is left as build-asan/crash-*/timeout-*.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
if [ ! -f build-asan/build.ninja ]; then
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
        -DTEXBAKE_SANITIZE=ON -DTEXBAKE_FUZZ=ON -DTEXBAKE_BUILD_BENCH=OFF >/dev/null
fi
cmake --build build-asan --parallel --target texbake_fuzz_graph texbake_fuzz_image texbake_fuzz_pbrt texbake_app
export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

# Image seeds: each is one byte naming the format (0 png, 1 jpg, 2 tif,
# 3 exr, 4 hdr; the fuzz target's table) followed by the file.
seeds=build-asan/image-seeds
rm -rf "$seeds" && mkdir -p "$seeds/files"
cat > "$seeds/files/seeds.json" <<'JSON'
{"version": 1, "resolution": [16, 12],
 "nodes": {"c": {"type": "checkerboard", "tex1": [1, 0.4, 0.1], "tex2": [0, 0.2, 0.9],
                 "mapping": {"type": "mapping", "kind": "uv", "uscale": 4, "vscale": 3}},
           "n": {"type": "fbm", "mapping": {"type": "mapping", "kind": "solid", "transform": [{"scale": 6}]}}},
 "outputs": [{"node": "c", "file": "rgb8.png"}, {"node": "n", "file": "grey16.png", "dtype": "uint16"},
             {"node": "c", "file": "rgb.jpg"}, {"node": "c", "file": "rgb16.tif", "dtype": "uint16"},
             {"node": "n", "file": "greyf.tif", "dtype": "float"}, {"node": "c", "file": "rgbh.exr"},
             {"node": "n", "file": "greyf.exr", "dtype": "float"}, {"node": "c", "file": "rgb.hdr"}]}
JSON
ASAN_OPTIONS=detect_leaks=0 ./build-asan/texbake render "$seeds/files/seeds.json" --quiet
for f in "$seeds"/files/*.png "$seeds"/files/*.jpg "$seeds"/files/*.tif "$seeds"/files/*.exr "$seeds"/files/*.hdr; do
  case "$f" in *.png) k=0;; *.jpg) k=1;; *.tif) k=2;; *.exr) k=3;; *.hdr) k=4;; esac
  b=$(basename "$f"); size=$(stat -c %s "$f")
  for cut in "$size" 8 $((size / 2)) $((size - 4)); do
    { printf "\\x0$k"; head -c "$cut" "$f"; } > "$seeds/$b.$cut"
  done
done
mkdir -p build-asan/corpus build-asan/corpus-image

run() {  # TARGET [LIBFUZZER-FLAGS...] CORPUS SEEDS...
  local target=$1; shift
  ./build-asan/tests/fuzz/"$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 \
    -artifact_prefix=build-asan/ -print_final_stats=1 "$@"
}
run texbake_fuzz_graph -timeout=2 -dict=tests/fuzz/graph.dict build-asan/corpus tests/fuzz/seeds tests/fuzz/regressions data/examples data/bench
mkdir -p build-asan/corpus-pbrt build-asan/pbrt-seeds
cp data/pbrt/*.pbrt tests/fuzz/pbrt-seeds/*.pbrt build-asan/pbrt-seeds/
run texbake_fuzz_pbrt build-asan/corpus-pbrt build-asan/pbrt-seeds
# The image target fuzzes without leak checks (the fast unwinder cannot see
# through the uninstrumented libraries, so a leak inside OpenImageIO could
# not be told from one of texbake's), then replays everything it kept with
# full stacks and the suppressions of tests/fuzz/lsan_image.supp: any other
# leak fails.
# tests/fuzz/image-regressions: inputs that once failed (each file's name says
# how), replayed with the seeds.
cp tests/fuzz/image-regressions/* "$seeds"/
ASAN_OPTIONS=detect_leaks=0 run texbake_fuzz_image build-asan/corpus-image "$seeds"
ASAN_OPTIONS=detect_leaks=1:fast_unwind_on_malloc=0 \
LSAN_OPTIONS=suppressions=tests/fuzz/lsan_image.supp:print_suppressions=0 \
  ./build-asan/tests/fuzz/texbake_fuzz_image -runs=0 -timeout=30 -artifact_prefix=build-asan/ \
  build-asan/corpus-image "$seeds" 2>&1 | tail -n 3

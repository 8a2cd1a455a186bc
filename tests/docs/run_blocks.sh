#!/usr/bin/env bash
# Every documented command is a test. Extracts each fenced ```sh / ```bash
# block of the given Markdown files and runs it, in order within its file, in
# a scratch copy of the source tree (one copy per file) with the built
# texbake first on PATH, under `bash -e -o pipefail`.
#
# Info-string markers after the language:
#   no-run      not run (a command that needs what a test cannot have, e.g. a
#               render farm or root); keep these few
#   exit=N      the block must end with status N (e.g. a diff that warns)
#   screenshot=PATH  the block takes a browser screenshot to PATH (from the
#               source folder): its pixels depend on the machine's fonts, so
#               PATH must be an image of the committed one's size, not the
#               same bytes
# Afterwards every image the page shows (![](path)) must exist in the source
# tree and must have been written by one of the page's blocks, or be shown
# by another page whose runnable blocks write it (that page's own run then
# checks that they do). An image a block writes must equal the committed one
# byte for byte — pixels and metadata; the blocks run without
# SOURCE_DATE_EPOCH, so texbake writes no time stamp — else the picture is
# stale: the failure names it and how to regenerate it.
#
# usage: run_blocks.sh TEXBAKE_EXE SOURCE_DIR PAGE.md [OTHER_PAGE.md...]
# (only PAGE's blocks run; the others are read for images made elsewhere).
# The README's first block, the fresh-machine setup, is no-run here:
# scripts/fresh-machine-check.sh runs it on a clean Debian root.
# TEXBAKE_DOCS_KEEP=1 keeps the scratch copies for a look.
set -uo pipefail
exe=$(readlink -f "$1"); src=$(readlink -f "$2"); page=$3; shift 3
others=("$@")
bindir=$(mktemp -d)
ln -s "$exe" "$bindir/texbake"
# The Python module as built beside the program (build/python), and the
# interpreter it was built for as python3 (TEXBAKE_PYTHON, set by CTest).
export PYTHONPATH="$(dirname "$exe")/python${PYTHONPATH:+:$PYTHONPATH}"
[ -n "${TEXBAKE_PYTHON:-}" ] && ln -s "$TEXBAKE_PYTHON" "$bindir/python3"
run=0 skipped=0 failed=0
scratches=("$bindir")
cleanup() { [ "${TEXBAKE_DOCS_KEEP:-0}" = 1 ] || rm -rf "${scratches[@]}"; }
trap cleanup EXIT

# Prints the runnable blocks of a page (for the cross-page image check).
runnable_text() {
  awk '!inb && /^```(sh|bash)([ \t].*)?$/ { inb=1; skip=($0 ~ /no-run/); next }
       inb && /^```[ \t]*$/ { inb=0; next }
       inb && !skip { print }' "$1"
}
norun_text() {
  awk '!inb && /^```(sh|bash)([ \t].*)?$/ { inb=1; keep=($0 ~ /no-run/); next }
       inb && /^```[ \t]*$/ { inb=0; next }
       inb && keep { print }' "$1"
}
shown() { grep -o '!\[[^]]*\]([^)]*)' "$1" | sed 's/.*](\([^)]*\))/\1/'; }

screens=()
for md in "$page"; do
  rel=${md#"$src"/}
  scratch=$(mktemp -d)
  scratches+=("$scratch")
  # The tree as a user's clone has it: no build folders, no earlier output.
  # Copied with their times set to 1970, so whatever a block writes is newer
  # than the stamp without waiting out the file system's time resolution.
  tar -C "$src" --exclude=./build\* --exclude=./out --exclude=./.git --exclude=./tmp --mtime=@0 -cf - . | tar -C "$scratch" -xf -
  stamp="$scratch/.docs-start"
  touch -d @1 "$stamp"
  blocks="$scratch/.docblocks"; mkdir -p "$blocks"
  # One file per block: NNN.sh, with NNN.info holding "LINE LANG MARKERS...".
  awk -v dir="$blocks" '
    !inb && /^```(sh|bash)([ \t].*)?$/ { n++; inb=1; f=sprintf("%s/%03d.sh", dir, n);
        info=substr($0, 4); printf "%d %s\n", NR, info > sprintf("%s/%03d.info", dir, n); printf "" > f; next }
    !inb && /^```/ { other=!other; next }
    inb && /^```[ \t]*$/ { inb=0; close(f); next }
    inb { print >> f }' "$md"
  for b in "$blocks"/*.sh; do
    [ -e "$b" ] || continue
    read -r line lang markers < "${b%.sh}.info"
    expect=0 norun=0
    for m in $markers; do
      case $m in
        no-run) norun=1 ;;
        exit=*) expect=${m#exit=} ;;
        screenshot=*) screens+=("${m#screenshot=}") ;;
        *) echo "FAIL $rel:$line: unknown marker \"$m\" (know: no-run, exit=N, screenshot=PATH)"; failed=$((failed + 1)); continue 2 ;;
      esac
    done
    if [ $norun = 1 ]; then
      skipped=$((skipped + 1)); echo "skip $rel:$line (no-run)"; continue
    fi
    t0=$(date +%s.%N)
    (cd "$scratch" && env -u SOURCE_DATE_EPOCH PATH="$bindir:$PATH" timeout 600 bash -e -o pipefail "$b") > "${b%.sh}.log" 2>&1
    status=$?
    secs=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
    run=$((run + 1))
    if [ "$status" = "$expect" ]; then
      echo "ok   $rel:$line (exit $status, ${secs} s)"
    else
      failed=$((failed + 1))
      echo "FAIL $rel:$line: exit $status, documented $expect (${secs} s); the block:"
      sed 's/^/    | /' "$b"; echo "  its output:"; tail -20 "${b%.sh}.log" | sed 's/^/    > /'
    fi
  done
  # Images the page shows: in the repository, and made by its commands.
  mddir=$(dirname "$md")
  for img in $(shown "$md"); do
    case $img in http*|/*) echo "FAIL $rel: image $img is not a path in the repository"; failed=$((failed + 1)); continue ;; esac
    p=$(realpath -m --relative-to="$src" "$mddir/$img")
    if [ ! -f "$src/$p" ]; then
      echo "FAIL $rel: shows $img, which does not exist"; failed=$((failed + 1))
    elif [ "$scratch/$p" -nt "$stamp" ] && [[ " ${screens[*]:-} " == *" $p "* ]]; then
      # A screenshot: the committed one's size (texbake diff exits 3 on another size, 4 if unreadable).
      "$exe" diff -q "$src/$p" "$scratch/$p" >/dev/null 2>&1; code=$?
      if [ $code -le 2 ]; then
        echo "ok   $rel: $img is what its screenshot block makes (the same size; pixels depend on fonts)"
      else
        failed=$((failed + 1)); echo "FAIL $rel: $img: its screenshot block made an image of another size, or none (diff exit $code)"
      fi
    elif [ "$scratch/$p" -nt "$stamp" ]; then
      # Made by this page's commands: the committed picture must be what they make.
      if cmp -s "$src/$p" "$scratch/$p"; then
        echo "ok   $rel: $img is what its commands make (byte for byte)"
      else
        failed=$((failed + 1))
        echo "FAIL $rel: $img is stale: its commands now make another file (pixels: $("$exe" diff -q --fail 0 --warn 0 "$src/$p" "$scratch/$p" >/dev/null 2>&1 && echo same || echo differ));"
        echo "     regenerate it: TEXBAKE_DOCS_KEEP=1 bash tests/docs/run_blocks.sh ... then copy it from the scratch copy, or run the page's blocks from the source folder"
      fi
    else
      elsewhere=""
      for o in "${others[@]}"; do
        [ "$(readlink -f "$o")" = "$(readlink -f "$md")" ] && continue
        od=$(dirname "$o")
        for oi in $(shown "$o"); do
          [ "$(realpath -m --relative-to="$src" "$od/$oi")" = "$p" ] || continue
          runnable_text "$o" | grep -qF "$(basename "$p")" && elsewhere=${o#"$src"/}
        done
      done
      # A block too slow to run (the full bench suite) may make an image;
      # it must at least name it, and say why it is not run.
      norun_maker=""
      for o in "$md" "${others[@]}"; do
        norun_text "$o" | grep -qF "$p" && norun_maker=${o#"$src"/}
      done
      if [ -n "$elsewhere" ]; then
        echo "ok   $rel: shows $img, made by the commands of $elsewhere"
      elif [ -n "$norun_maker" ]; then
        echo "ok   $rel: shows $img, made by a no-run block of $norun_maker"
      else
        echo "FAIL $rel: shows $img, which none of its commands writes"; failed=$((failed + 1))
      fi
    fi
  done
done
echo "docs: $run blocks run, $skipped not run (no-run), $failed failures"
[ $failed -eq 0 ]

#!/usr/bin/env bash
# docs/format.md's node tables must be exactly what the registry prints
# (`texbake nodes --markdown`), so the reference cannot drift from the code.
# usage: check_node_tables.sh TEXBAKE_EXE FORMAT_MD
set -euo pipefail
exe=$1 md=$2
page=$(awk '/^<!-- nodes:end/{f=0} f; /^<!-- nodes:begin/{f=1}' "$md")
[ -n "$page" ] || { echo "$md has no <!-- nodes:begin --> ... <!-- nodes:end --> section"; exit 1; }
gen=$("$exe" nodes --markdown)   # both through $(...): trailing blank lines do not count
if ! diff -u <(printf '%s\n' "$page") <(printf '%s\n' "$gen") > /tmp/node_tables.$$.diff; then
  echo "$md's node tables differ from \`texbake nodes --markdown\` (- page, + registry):"
  cat /tmp/node_tables.$$.diff; rm -f /tmp/node_tables.$$.diff
  echo "regenerate the section between the markers with: texbake nodes --markdown"
  exit 1
fi
rm -f /tmp/node_tables.$$.diff
echo "node tables match the registry ($(grep -c '^#### ' <<<"$page") types)"

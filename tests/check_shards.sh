#!/usr/bin/env bash
# The CTest entries run the doctest cases in shards found by matching
# "^TEST_CASE(" in each file (tests/CMakeLists.txt). A case written another
# way would be in no shard and never run: fail when the number of matching
# lines differs from the number of cases doctest itself has.
#   check_shards.sh TEST_PROGRAM TESTS_DIR
set -euo pipefail
lines=$(cat "$2"/*/test_*.cpp | grep -c "^TEST_CASE(")
cases=$("$1" --count --no-version | sed -n 's/.*passing the current filters: *\([0-9]*\).*/\1/p')
echo "TEST_CASE lines: $lines, doctest cases: $cases"
[ "$lines" = "$cases" ]

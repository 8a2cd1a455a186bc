#!/usr/bin/env bash
# A user's clone is all a user has: no file of the repository may point at
# the team's shared folder beside it (the pattern is spelled so that this
# file does not match itself).
# usage: self_contained.sh SOURCE_DIR
set -euo pipefail
cd "$1"
pattern='\.\./''shared'
if grep -rnI --exclude-dir='build*' --exclude-dir=.git --exclude-dir=out -e "$pattern" . ; then
  echo "the files above refer to a folder outside the repository"
  exit 1
fi
echo "no file refers to a folder outside the repository"

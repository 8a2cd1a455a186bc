#!/usr/bin/env bash
# The per-instruction-set loops (camera, noise, sub-sampling, cells, encode, mapping, EWA: the
# objects generated as *_avx2.cpp, *_avx512.cpp, *_avx512vbmi.cpp) must not define a weak
# function: the linker keeps one copy of a weak (inline, not inlined)
# function for the whole program, and if it keeps the AVX-512 one, baseline
# code calls AVX-512 instructions on a CPU without them. Helpers the loops
# share with baseline code have internal linkage for that reason
# (core/trig.h, geometry/curved.h, textures/gaussian.h). Weak data (V: type
# information) is harmless and allowed.
#   check_isa_objects.sh OBJECT...   (a ;-separated list is split too)
set -euo pipefail
checked=0 bad=0
for arg in "$@"; do
  IFS=';' read -r -a objs <<< "$arg"
  for o in "${objs[@]}"; do
    case "$o" in *_avx2.cpp.o|*_avx512.cpp.o|*_avx512vbmi.cpp.o) ;; *) continue ;; esac
    checked=$((checked + 1))
    weak=$(nm -C "$o" | awk '$2 == "W" || $1 == "W"' || true)
    if [ -n "$weak" ]; then
      echo "$o defines weak functions another build's callers could be linked to:"
      echo "$weak"
      bad=$((bad + 1))
    fi
  done
done
echo "per-ISA objects checked: $checked, with weak functions: $bad"
[ "$checked" -ge 6 ] && [ "$bad" -eq 0 ]

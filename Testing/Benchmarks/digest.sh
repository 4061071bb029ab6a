#!/bin/bash
# digest.sh BUILD OUT [--quick] -- one mesh_digest line per shared model and configuration:
# lattice none, cubic, hexagonal and adaptive without improvement, and the default options
# (hexagonal with improvement); --quick: lattice none and the default only. BUILD is a CMake
# build folder of this repository (its libfragmesh_core.a and source headers are used).
# `diff` two outputs to see whether a change altered any mesh. Not a test: a tool.
set -u
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
BUILD=$(readlink -f "$1"); OUT=$2; QUICK=${3:-}
SRC=$(grep '^fragmesh_SOURCE_DIR' "$BUILD/CMakeCache.txt" | cut -d= -f2)
DATA=${FRAGMESH_SHARED_DATA:-$SRC/../shared/data}
EXE=$BUILD/mesh_digest
cc -O2 -std=c11 -I"$SRC/Mesher/include" -I"$SRC/Testing/Core" "$here/mesh_digest.c" \
  "$SRC/Testing/Core/support_vtp_reader.c" "$BUILD/Mesher/libfragmesh_core.a" -lgmp -lm -pthread -o "$EXE" || exit 1
: > "$OUT"
for f in "$DATA"/*.vtp; do
  n=$(basename "$f" .vtp); case $n in bad_*) continue;; esac
  if [ "$QUICK" = --quick ]; then cfgs="0:0 2:1"; else cfgs="0:0 1:0 2:0 3:0 2:1"; fi
  for c in $cfgs; do
    l=${c%:*}; i=${c#*:}
    echo "$n L$l I$i $(timeout 600 "$EXE" "$f" $l $i 2>/dev/null || echo FAILED)" >> "$OUT"
  done
done

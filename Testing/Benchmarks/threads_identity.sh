#!/bin/bash
# threads_identity.sh BUILD [--quick] [THREADS...] -- the mesh does not depend on the thread
# count: every shared model (bad_* included: their errors) is meshed by mesh_digest with
# each thread count (default 1 2 3 8) in digest.sh's configurations (lattice none, cubic,
# hexagonal, adaptive without improvement, and the defaults; --quick: lattice none and the
# defaults), and the digest lines -- counts and hashes of every result array, or the
# status, entities and message of the error -- must be equal for all thread counts.
# Prints one line per model and configuration (same/DIFFERENT) and the differing lines;
# exits 1 when any differ. BUILD is a CMake build folder of this repository. Minutes: a
# check for the lead, not a ctest (test_threads_identical is the cheap one).
set -u
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
BUILD=$(readlink -f "$1"); shift
QUICK=
if [ "${1:-}" = --quick ]; then QUICK=1; shift; fi
THREADS=${*:-1 2 3 8}
SRC=$(grep '^fragmesh_SOURCE_DIR' "$BUILD/CMakeCache.txt" | cut -d= -f2)
DATA=${FRAGMESH_SHARED_DATA:-$SRC/../shared/data}
EXE=$BUILD/mesh_digest
cc -O2 -std=c11 -I"$SRC/Mesher/include" -I"$SRC/Testing/Core" "$here/mesh_digest.c" \
  "$SRC/Testing/Core/support_vtp_reader.c" "$BUILD/Mesher/libfragmesh_core.a" -lgmp -lm \
  -pthread -o "$EXE" || exit 1
if [ -n "$QUICK" ]; then cfgs="0:0 2:1"; else cfgs="0:0 1:0 2:0 3:0 2:1"; fi
bad=0
for f in "$DATA"/*.vtp; do
  n=$(basename "$f" .vtp)
  case $n in bad_*) c=2:1;; *) c=$cfgs;; esac
  for cfg in $c; do
    l=${cfg%:*}; i=${cfg#*:}
    first=; differs=
    lines=
    for t in $THREADS; do
      line=$(timeout 600 "$EXE" "$f" "$l" "$i" "$t" 2>/dev/null || echo FAILED)
      lines+="  threads $t: $line"$'\n'
      if [ -z "$first" ]; then first=$line; elif [ "$line" != "$first" ]; then differs=1; fi
    done
    if [ -n "$differs" ]; then
      echo "$n L$l I$i DIFFERENT"; printf '%s' "$lines"; bad=1
    else
      echo "$n L$l I$i same (threads $THREADS): ${first:0:60}"
    fi
  done
done
exit $bad

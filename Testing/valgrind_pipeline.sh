#!/bin/bash
# Valgrind memcheck on the whole constrained pipeline (validate, adaptive lattice, Delaunay,
# edge and face recovery, classification, improvement) of bundled models from Data/:
#   layered_fault_box (relative spacing 0.05: ~10^4 tets, lattice points, Steiner points on
#   the fault, hundreds of bad tets for the improvement) and dangling_fault (0.03: a fault
#   ending inside a region).
# The driver is Testing/Benchmarks/bench_scale.c (reads the .vtp with support_vtp_reader.c,
# fm_mesh_build, reads every result array through the statistics, frees everything), compiled
# here with -O1 -g together with the core's sources, so that valgrind's reports carry lines.
# Fails (exit 1) on any invalid read/write, use of uninitialised values, or a definite or
# indirect leak; possible/reachable blocks are shown but do not fail.
# Usage: Testing/valgrind_pipeline.sh [WORK_DIR]   (default build-tests/valgrind beside the sources)
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-$src/build-tests/valgrind}
mkdir -p "$work"
export DEBIAN_FRONTEND=noninteractive
# shellcheck source=need.sh
source "$src/Testing/need.sh"
need build-essential libgmp-dev valgrind

exe=$work/pipeline_driver
# shellcheck disable=SC2046
cc -std=c11 -O1 -g -ffp-contract=off -fno-fast-math -I"$src/Mesher/include" -I"$src/Mesher/src" \
  -I"$src/Testing/Core" "$src/Testing/Benchmarks/bench_scale.c" "$src/Testing/Core/support_vtp_reader.c" \
  $(find "$src/Mesher/src" -name '*.c' | sort) -lgmp -lm -o "$exe"

status=0
for run in "layered_fault_box 0.05" "dangling_fault 0.03"; do
  set -- $run
  model=$src/Data/$1.vtp
  [ -f "$model" ] || { echo "valgrind_pipeline: $model is missing" >&2; exit 1; }
  log=$work/$1.valgrind.log
  echo "=== valgrind_pipeline: $1 (adaptive lattice, relative spacing $2, improvement on) ==="
  set +e
  valgrind --tool=memcheck --leak-check=full --show-leak-kinds=definite,indirect,possible \
    --errors-for-leak-kinds=definite,indirect --error-exitcode=1 --track-origins=yes \
    --log-file="$log" "$exe" "$model" --lattice adaptive --spacing "$2" > "$work/$1.out"
  rc=$?
  set -e
  grep -E '^(tets|points|lattice inserted|bad tets|seconds total):' "$work/$1.out" | sed 's/^/  /'
  grep -E 'ERROR SUMMARY|definitely lost|indirectly lost|possibly lost|still reachable|in use at exit' "$log" |
    sed -E 's/^==[0-9]+== */  /'
  if [ $rc -ne 0 ]; then
    echo "valgrind_pipeline: $1 FAILED (exit $rc), see $log" >&2
    status=1
  fi
done
[ $status -eq 0 ] && echo "=== valgrind_pipeline: no invalid accesses, no leaks ==="
exit $status

#!/bin/bash
# Issue 5's lattice figures on shared models (improvement off). Not part of the test run.
#   Testing/Benchmarks/bench_lattice.sh [--build DIR] [--spacing REL] [--coarse X] [--guard F]
#                                       [--lattices none,cubic,hexagonal,adaptive] [--improve 0|1]
#                                       [MODEL ...]
# --spacing 0 is the automatic spacing (see Mesher/src/model/lattice.h).
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$src/build-tests/core
spacing=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --spacing|--coarse|--guard|--lattices|--improve) spacing+=("$1" "$2"); shift 2 ;;
    *) break ;;
  esac
done
models=("$@")
[ ${#models[@]} -gt 0 ] || models=(elephant fandisk layers_fault)
data=$src/../shared/data
[ -d "$data" ] || { echo "bench_lattice: $data is absent"; exit 0; }
[ -f "$build/Mesher/libfragmesh_core.a" ] || { echo "build the core first into $build"; exit 1; }
exe=$build/bench_lattice
cc -O2 -std=c11 -I"$src/Mesher/include" -I"$src/Testing/Core" "$src/Testing/Benchmarks/bench_lattice.c" \
  "$build/Testing/Core/libfragmesh_test_support.a" "$build/Mesher/libfragmesh_core.a" -lgmp -lm -o "$exe"
paths=()
for m in "${models[@]}"; do paths+=("$data/$m.vtp"); done
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
"$exe" "${spacing[@]}" "${paths[@]}"

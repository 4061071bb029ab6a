#!/bin/bash
# The measured plan of a build past one machine: a model split into 16 or 64 parts, the
# interface stage once, then every part one after the other on this machine (each in its own
# process, bench_parts.c), and from the figures the critical path (interface stage + slowest
# part) and the speedup and efficiency expected on 16 and 64 ranks, against the one-process
# build of the same model and options.
#   Testing/Benchmarks/bench_parts.sh [--build DIR] [--spacing REL] [--lattice KIND]
# Models: grid:4 (the unit cube in 4 x 4 x 4 cubic regions: 64 parts possible; no shared
# model has 16 regions) and layers_fault from ../shared/data (8 regions: 16 or 64 parts need
# cut surfaces, which the core does not make; it runs with its 8 parts).
# Times are CPU seconds of the building thread; peak memory is each process's ru_maxrss.
# Needs the core built in DIR (default build-tests/core). Not part of the test run.
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$src/build-tests/core
spacing=0.01
lattice=hexagonal
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --spacing) spacing=$2; shift 2 ;;
    --lattice) lattice=$2; shift 2 ;;
    *) echo "bench_parts: unknown option $1" >&2; exit 2 ;;
  esac
done
for lib in Mesher/libfragmesh_core.a Testing/Core/libfragmesh_test_support.a; do
  [ -f "$build/$lib" ] || { echo "bench_parts: build the core first into $build ($lib)" >&2; exit 1; }
done
exe=$build/bench_parts
cc -O2 -std=c11 -Wall -Wextra -Wno-format-truncation -I"$src/Mesher/include" -I"$src/Testing/Core" \
  "$src/Testing/Benchmarks/bench_parts.c" "$build/Testing/Core/libfragmesh_test_support.a" \
  "$build/Mesher/libfragmesh_core.a" -lgmp -lm -pthread -o "$exe"
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)  lattice: $lattice  relative spacing: $spacing"
for parts in 16 64; do
  echo "=== grid:4, $parts parts"
  "$exe" grid:4 --parts "$parts" --spacing "$spacing" --lattice "$lattice" || true
done
model=$src/../shared/data/layers_fault.vtp
if [ -f "$model" ]; then
  echo "=== layers_fault, 16 parts asked"
  "$exe" "$model" --parts 16 --spacing "$spacing" --lattice "$lattice" || true
else
  echo "=== layers_fault: $model is absent, skipped"
fi

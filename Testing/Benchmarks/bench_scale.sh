#!/bin/bash
# Issue 7's scale figures: layers_fault (../shared/data) meshed with a hexagonal lattice fine
# enough for about 10^6, 4*10^6 and 10^7 tets, improvement on, one process per size.
#   Testing/Benchmarks/bench_scale.sh [--build DIR] [--lattice hexagonal|cubic]
#                                     [--targets "1e6 4e6 1e7"] [--model PATH] [--passes N]
# The spacing of each size comes from two calibration runs (relative spacings 0.02 and 0.012,
# improvement off): tets = a / s^3 + b (lattice tets fill the volume, b is the surface's
# share), solved for s at each target. Prints the calibration, then per size: tets, points,
# seconds per stage (the core's, wall clock) and total, wall and CPU seconds of fm_mesh_build,
# peak RSS (VmHWM), bytes per output tet, tets/s, and last the growth of time against n log n
# from the smallest to the largest size (ratio <= 1: no worse than n log n).
# Needs the core built in DIR (Mesher/libfragmesh_core.a, Testing/Core/libfragmesh_test_support.a;
# default build-tests/core). Not part of the test run: 10^7 tets take ~4 GB and minutes.
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$src/build-tests/core
lattice=hexagonal
targets="1e6 4e6 1e7"
model=$src/../shared/data/layers_fault.vtp
passes=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --lattice) lattice=$2; shift 2 ;;
    --targets) targets=$2; shift 2 ;;
    --model) model=$2; shift 2 ;;
    --passes) passes=(--passes "$2"); shift 2 ;;
    *) echo "bench_scale: unknown option $1" >&2; exit 2 ;;
  esac
done
[ -f "$model" ] || { echo "bench_scale: $model is absent, nothing to do"; exit 0; }
for lib in Mesher/libfragmesh_core.a Testing/Core/libfragmesh_test_support.a; do
  [ -f "$build/$lib" ] || { echo "bench_scale: build the core first into $build ($lib)" >&2; exit 1; }
done
exe=$build/bench_scale
cc -O2 -std=c11 -Wall -Wextra -Wpedantic -I"$src/Mesher/include" -I"$src/Testing/Core" \
  "$src/Testing/Benchmarks/bench_scale.c" "$build/Testing/Core/libfragmesh_test_support.a" \
  "$build/Mesher/libfragmesh_core.a" -lgmp -lm -o "$exe"
work=$(mktemp -d "${TMPDIR:-/tmp}/fragmesh-scale.XXXXXX")
trap 'rm -rf "$work"' EXIT
key() { grep -m1 "^$2:" "$1" | sed "s/^$2: *//"; }

echo "load: $(cut -d' ' -f1-3 /proc/loadavg)  model: $model  lattice: $lattice"
"$exe" "$model" --spacing 0.02 --lattice "$lattice" --improve 0 > "$work/cal1"
"$exe" "$model" --spacing 0.012 --lattice "$lattice" --improve 0 > "$work/cal2"
t1=$(key "$work/cal1" tets); t2=$(key "$work/cal2" tets)
echo "calibration (improvement off): spacing 0.02 -> $t1 tets, 0.012 -> $t2 tets"

i=0
for n in $targets; do
  s=$(awk -v t1="$t1" -v t2="$t2" -v n="$n" 'BEGIN {
    x1 = 1 / 0.02^3; x2 = 1 / 0.012^3; a = (t2 - t1) / (x2 - x1); b = t1 - a * x1;
    if (n <= b) { print 0.02; exit } printf "%.6g", (a / (n - b))^(1/3) }')
  echo "--- target $n tets: relative spacing $s"
  "$exe" "$model" --spacing "$s" --lattice "$lattice" ${passes[@]+"${passes[@]}"} > "$work/run$i"
  sed 's/^/  /' "$work/run$i"
  i=$((i + 1))
done

echo "=== bench_scale: $model, $lattice lattice, improvement on ==="
printf '%-10s %-9s %-9s %-7s %-7s %-7s %-7s %-7s %-7s %-7s %-8s %-8s %-8s %-9s %-7s %-9s\n' \
  target tets points valid lattice delaun edges faces classif improve total wall cpu "RSS MiB" "B/tet" "tets/s"
i=0
for n in $targets; do
  f=$work/run$i
  printf '%-10s %-9s %-9s %-7s %-7s %-7s %-7s %-7s %-7s %-7s %-8s %-8s %-8s %-9s %-7s %-9s\n' "$n" \
    "$(key "$f" tets)" "$(key "$f" points)" "$(key "$f" 'seconds validate')" \
    "$(key "$f" 'seconds lattice')" "$(key "$f" 'seconds delaunay')" "$(key "$f" 'seconds edges')" \
    "$(key "$f" 'seconds faces')" "$(key "$f" 'seconds classify')" "$(key "$f" 'seconds improve')" \
    "$(key "$f" 'seconds total')" "$(key "$f" 'seconds wall')" "$(key "$f" 'seconds cpu')" \
    "$(awk -v k="$(key "$f" 'peak rss kB')" 'BEGIN{printf "%.0f", k/1024}')" \
    "$(key "$f" 'bytes per tet')" "$(key "$f" 'tets per second')"
  i=$((i + 1))
done
last=$((i - 1))
awk -v n1="$(key "$work/run0" tets)" -v n2="$(key "$work/run$last" tets)" \
    -v w1="$(key "$work/run0" 'seconds wall')" -v w2="$(key "$work/run$last" 'seconds wall')" \
    -v c1="$(key "$work/run0" 'seconds cpu')" -v c2="$(key "$work/run$last" 'seconds cpu')" 'BEGIN {
  g = (n2 * log(n2)) / (n1 * log(n1));
  printf "growth %d -> %d tets: n log n grows x%.2f; wall time x%.2f (ratio %.2f), cpu time x%.2f (ratio %.2f)\n",
    n1, n2, g, w2 / w1, (w2 / w1) / g, c2 / c1, (c2 / c1) / g }'

#!/bin/bash
# The boundary sizing and the lattice's grading against tetgen -pq1.414MQ on the same input
# in the same run: per model, fragmesh's tets, bad tets after the improvement, the bad tets
# the independent checker does not excuse (../shared/tools/unforced_bad.py) and its
# smallest dihedral, verify_mesh.py's verdict (validity, conformity, boundary, region
# volumes of the JSON sidecar) and largest relative volume error, fragmesh's CPU seconds,
# tetgen's tets and CPU seconds, and the ratio of the tet counts. Not part of the test run.
#   Testing/Benchmarks/bench_sizing.sh [--build DIR] [--workdir DIR] [--lattice K] [MODEL.vtp ...]
# Default models: every ../shared/data/*.vtp but the invalid bad_*, and Data/*.vtp.
set -uo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$src/build
work=${TMPDIR:-/tmp}/fragmesh-bench-sizing
lattice=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --workdir) work=$2; shift 2 ;;
    --lattice) lattice=(--lattice "$2"); shift 2 ;;
    -h|--help) sed -n 2,9p "$0"; exit 0 ;;
    *) break ;;
  esac
done
models=("$@")
if [ ${#models[@]} -eq 0 ]; then
  for m in "$src"/../shared/data/*.vtp "$src"/Data/*.vtp; do
    case $(basename "$m") in bad_*) ;; *) models+=("$m") ;; esac
  done
fi
tools=$src/../shared/tools
command -v tetgen >/dev/null || { echo "bench_sizing: tetgen is missing"; exit 1; }
[ -f "$build/CMakeCache.txt" ] || cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null || exit 1
cmake --build "$build" -j2 --target fragmesh_core fragmesh_test_support >/dev/null ||
  { echo "bench_sizing: building the core in $build failed"; exit 1; }
mkdir -p "$work" || exit 1
inc="-I$src/Mesher/include -I$src/Mesher/src -I$src/Testing/Core"
lib="$build/Testing/Core/libfragmesh_test_support.a $build/Mesher/libfragmesh_core.a -lgmp -lm"
cc -O2 -std=c11 -Wall -Wextra $inc "$src/Testing/Benchmarks/bench_sizing.c" $lib -o "$work/bench_sizing" &&
cc -O2 -std=c11 -Wall -Wextra $inc "$src/Testing/Benchmarks/bench_improve.c" $lib -o "$work/bench_improve" || exit 1

echo "load at start: $(cut -d' ' -f1-3 /proc/loadavg)   lattice: ${lattice[1]:-default}"
printf "%-22s %8s %5s %6s %8s %5s %8s %6s %8s %6s %6s\n" model tets bad unforc "min unf" ok \
  "vol err" "cpu s" tetgen "cpu s" ratio
status=0
for m in "${models[@]}"; do
  n=$(basename "$m" .vtp); j=${m%.vtp}.json; d=$work/$n; mkdir -p "$d"
  r=$("$work/bench_sizing" "${lattice[@]}" "$m" "$d/mesh.vtu" 2>/dev/null)
  if [ -z "$r" ] || [[ $r == FAIL* ]]; then printf "%-22s %s\n" "$n" "${r:-failed}"; status=1; continue; fi
  read -r _ tets _ _ _ bad _ _ _ cpu <<<"$r"
  read -r unf minu < <(/usr/bin/python3 "$tools/unforced_bad.py" "$m" "$d/mesh.vtu" |
    python3 -c "import json,sys; d=json.load(sys.stdin); u=d['min_dihedral_unexcused']; print(d['unexcused'], '-' if u is None else '%.2f' % u)")
  read -r ok err < <(/usr/bin/python3 "$tools/verify_mesh.py" "$m" "$d/mesh.vtu" --boundary "$d/mesh.vtu.b.vtp" --json "$j" --quiet |
    python3 -c "import json,sys; d=json.load(sys.stdin); print(d['ok'], '%.1e' % d.get('region_volume_rel_err_max', -1))")
  [ "$ok" = True ] || status=1
  "$work/bench_improve" export "$m" "$d/$n" >/dev/null 2>&1
  /usr/bin/time -f "%U %S" -o "$d/tetgen.time" tetgen -pq1.414MQ "$d/$n.smesh" >/dev/null 2>&1
  if [ -f "$d/$n.1.ele" ]; then
    ttets=$(head -1 "$d/$n.1.ele" | cut -d' ' -f1); tcpu=$(awk '{printf "%.2f", $1 + $2}' "$d/tetgen.time")
    ratio=$(awk -v a="$tets" -v b="$ttets" 'BEGIN{printf "%.2f", a / b}')
  else ttets=failed; tcpu=-; ratio=-; fi
  printf "%-22s %8s %5s %6s %8s %5s %8s %6s %8s %6s %6s\n" "$n" "$tets" "$bad" "$unf" "$minu" "$ok" \
    "$err" "$cpu" "$ttets" "$tcpu" "$ratio"
  rm -f "$d"/mesh.vtu* "$d/$n".1.*
done
echo "load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
exit $status

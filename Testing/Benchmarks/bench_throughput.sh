#!/bin/bash
# Whole-process throughput: the `fragmesh` CLI (read the .vtp, mesh with the default options,
# write the .vtu and .boundary.vtp) against Gmsh HXT+optimize (Mesh.Algorithm3D=10,
# Mesh.Optimize=1 on the model merged as discrete surfaces, writing .msh) and `tetgen
# -pq1.414M`, on the same input in the same run, each with 1 thread and then with the thread
# counts of --threads. Not part of the test run.
#   Testing/Benchmarks/bench_throughput.sh [--fragmesh BIN] [--build DIR] [--threads "1 2"]
#                                          [--timeout S] [--workdir DIR] [MODEL ...]
# --fragmesh: the CLI (default build/bin/fragmesh); --build: a core build for the exporter and
# the quality measure of bench_improve.c (default build). Default models: every model of
# ../shared/data but bad_*.
#
# Per model and mesher: tets, wall and CPU (user + system) seconds of the whole process, peak
# RSS, tets per wall second, the bad share (min dihedral < 10 or max > 165 degrees) and the
# smallest and largest dihedral angles. The peers' quality is measured by bench_improve's
# `quality` (fm_tet_dihedral_range and fm_dihedral_is_bad on the tets they wrote); fragmesh's
# by the same core functions through its statistics. Ratio rows: fragmesh / Gmsh tets per
# second with one thread each, and fragmesh's speed-up with N threads over one, with whether
# the N-thread mesh file has the same bytes as the one-thread file (it must).
set -uo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$src/build
fragmesh=
threads="1 2"
limit=600
work=${TMPDIR:-/tmp}/fragmesh-bench-throughput
while [ $# -gt 0 ]; do
  case "$1" in
    --fragmesh) fragmesh=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --timeout) limit=$2; shift 2 ;;
    --workdir) work=$2; shift 2 ;;
    -h|--help) sed -n 2,19p "$0"; exit 0 ;;
    *) break ;;
  esac
done
[ -n "$fragmesh" ] || fragmesh=$build/bin/fragmesh
[ -x "$fragmesh" ] || { echo "bench_throughput: no fragmesh CLI at $fragmesh (--fragmesh)" >&2; exit 1; }
data=$src/../shared/data
[ -d "$data" ] || { echo "bench_throughput: $data is absent; nothing to do"; exit 0; }
models=("$@")
if [ ${#models[@]} = 0 ]; then
  for f in "$data"/*.vtp; do n=$(basename "$f" .vtp); case $n in bad_*) ;; *) models+=("$n") ;; esac; done
fi
for tool in tetgen gmsh /usr/bin/time; do
  command -v "$tool" >/dev/null || { echo "bench_throughput: $tool missing (apt-get install tetgen gmsh time)" >&2; exit 1; }
done
for lib in Mesher/libfragmesh_core.a Testing/Core/libfragmesh_test_support.a; do
  [ -f "$build/$lib" ] || { echo "bench_throughput: build the core into $build first ($lib)" >&2; exit 1; }
done
mkdir -p "$work" || exit 1
exe=$work/bench_improve
cc -O2 -std=c11 -Wall -Wextra -I"$src/Mesher/include" -I"$src/Mesher/src" -I"$src/Testing/Core" \
  "$src/Testing/Benchmarks/bench_improve.c" "$build/Testing/Core/libfragmesh_test_support.a" \
  "$build/Mesher/libfragmesh_core.a" -lgmp -lm -o "$exe" || exit 1

echo "load at start: $(cut -d' ' -f1-3 /proc/loadavg)   ($(nproc) cores; timeout ${limit} s per run)"
echo "tetgen: $(dpkg-query -W -f '${Version}' tetgen 2>/dev/null || echo ?)   gmsh: $(gmsh --version 2>&1)"
# "wall cpu rss_mib" of a /usr/bin/time -f "%e %U %S %M" file.
timed() { awk 'END{ if (NF >= 4) printf "%s %.2f %.0f", $1, $2 + $3, $4 / 1024; else print "- - -" }' "$1"; }
row() { # model mesher threads tets bad min max wall cpu rss
  awk -v m="$1" -v t="$2" -v n="$3" -v tets="$4" -v bad="$5" -v mn="$6" -v mx="$7" -v w="$8" -v c="$9" -v r="${10}" \
    'BEGIN{ share = tets > 0 ? bad / tets : 0; rate = w > 0 ? tets / w : 0;
            if (mx != "-") mx = sprintf("%.2f", mx)
            printf "%-19s %-12s %3s %9d %9.0f %8.2e %7.2f %7s %8.2f %8.2f %7s\n", m, t, n, tets, rate, share, mn, mx, w, c, r }'
}
printf "%-19s %-12s %3s %9s %9s %8s %7s %7s %8s %8s %7s\n" model mesher thr tets "tets/s" "bad" \
  "min dih" "max dih" "wall s" "cpu s" "RSS MiB"
status=0
ratios=()
for m in "${models[@]}"; do
  in=$data/$m.vtp; d=$work/$m; mkdir -p "$d"
  [ -f "$in" ] || { echo "bench_throughput: no $in"; status=1; continue; }
  "$exe" export "$in" "$d/$m" >/dev/null || { echo "$m: export failed"; status=1; continue; }
  declare -A rate=()
  for n in 1 $threads; do
    [ -n "${rate[fm$n]:-}" ] && continue
    out=$d/fm$n.vtu
    timeout "$limit" /usr/bin/time -o "$d/fm$n.time" -f "%e %U %S %M" "$fragmesh" "$in" -o "$out" -q \
      --threads "$n" --stats-json "$d/fm$n.json" >"$d/fm$n.log" 2>&1
    rc=$?
    if [ $rc != 0 ]; then echo "$m fragmesh threads=$n failed (rc=$rc): $(tail -1 "$d/fm$n.log")"; status=1; continue; fi
    read -r tets bad mn < <(/usr/bin/python3 -c "import json;s=json.load(open('$d/fm$n.json'));st=s['statistics'];print(st['Tets'],st['BadTetsAfter'],s['min_dihedral_angle'])")
    read -r w c r < <(timed "$d/fm$n.time")
    row "$m" fragmesh "$n" "$tets" "$bad" "$mn" "-" "$w" "$c" "$r"
    rate[fm$n]=$(awk -v t="$tets" -v w="$w" 'BEGIN{print (w > 0 ? t / w : 0)}')
    if [ "$n" != 1 ] && [ -n "${rate[fm1]:-}" ]; then
      same=no; cmp -s "$d/fm1.vtu" "$out" && cmp -s "$d/fm1.boundary.vtp" "$d/fm$n.boundary.vtp" && same=yes
      [ $same = yes ] || status=1
      ratios+=("$m fragmesh threads=$n / threads=1: $(awk -v a="${rate[fm$n]}" -v b="${rate[fm1]}" 'BEGIN{printf "%.2f", a / b}')x tets/s, same bytes: $same")
    fi
  done
  for n in 1 $threads; do
    [ -n "${rate[gm$n]:-}" ] && continue
    (cd "$d" && timeout "$limit" /usr/bin/time -o gm$n.time -f "%e %U %S %M" gmsh "$m.geo" -3 -nt "$n" \
       -format msh2 -o "$m.gm$n.msh" >gm$n.log 2>&1)
    rc=$?
    if [ $rc != 0 ] || ! grep -q EndElements "$d/$m.gm$n.msh" 2>/dev/null; then
      echo "$m gmsh-hxt threads=$n failed (rc=$rc)"; rate[gm$n]=0; continue
    fi
    "$exe" quality msh2 "$d/$m.gm$n.msh" gmsh-hxt >"$d/gq$n.out" 2>&1
    # ROW: vtx tets before after forced min max volume gen imp
    read -r _ _ tets _ bad _ mn mx _ < <(grep -m1 '^ROW ' "$d/gq$n.out" | cut -d' ' -f2-)
    read -r w c r < <(timed "$d/gm$n.time")
    row "$m" gmsh-hxt "$n" "${tets:-0}" "${bad:-0}" "${mn:-0}" "${mx:-0}" "$w" "$c" "$r"
    rate[gm$n]=$(awk -v t="${tets:-0}" -v w="$w" 'BEGIN{print (w > 0 ? t / w : 0)}')
    rm -f "$d/$m.gm$n.msh"
  done
  t=$d/tetgen; mkdir -p "$t"; cp "$d/$m.smesh" "$t/"
  timeout "$limit" /usr/bin/time -o "$t/time" -f "%e %U %S %M" tetgen -pq1.414MQ "$t/$m.smesh" >"$t/log" 2>&1
  if [ -f "$t/$m.1.ele" ]; then
    "$exe" quality tetgen "$t/$m.1" tetgen >"$t/q.out" 2>&1
    read -r _ _ tets _ bad _ mn mx _ < <(grep -m1 '^ROW ' "$t/q.out" | cut -d' ' -f2-)
    read -r w c r < <(timed "$t/time")
    row "$m" tetgen-pq1.414 1 "${tets:-0}" "${bad:-0}" "${mn:-0}" "${mx:-0}" "$w" "$c" "$r"
    rm -f "$t/$m".1.*
  else
    echo "$m tetgen -pq1.414MQ failed"
  fi
  if awk -v g="${rate[gm1]:-0}" 'BEGIN{exit !(g > 0)}'; then
    ratios+=("$m fragmesh / gmsh-hxt tets/s, one thread each: $(awk -v a="${rate[fm1]:-0}" -v b="${rate[gm1]}" 'BEGIN{printf "%.2f", a / b}')x")
  fi
  rm -f "$d"/fm*.vtu "$d"/fm*.boundary.vtp
  unset rate
done
echo
printf '%s\n' "${ratios[@]}"
echo "load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
exit $status

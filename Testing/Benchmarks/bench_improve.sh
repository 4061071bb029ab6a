#!/bin/bash
# Issue 6's Table I: fragmesh (fm_options_default) against tetgen -pq1.414M, tetgen -pq1.2/10M
# and Gmsh HXT (Mesh.Algorithm3D=10, Mesh.Optimize=1, the surface merged as discrete
# surfaces) on the same input in the same run; the quality of every mesh is measured by the
# core's own function (bench_improve quality). Not part of the test run.
#   Testing/Benchmarks/bench_improve.sh [--build DIR] [--workdir DIR] [--timeout S]
#                                       [--lattice K] [--spacing REL] [--keep] [MODEL ...]
# Default models: elephant fandisk polyhedral_complex layers_fault (../shared/data/*.vtp).
set -uo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$src/build
work=${TMPDIR:-/tmp}/fragmesh-bench-improve
limit=300
keep=0
fmopts=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --workdir) work=$2; shift 2 ;;
    --timeout) limit=$2; shift 2 ;;
    --lattice|--spacing) fmopts+=("$1" "$2"); shift 2 ;;
    --keep) keep=1; shift ;;
    -h|--help) sed -n 2,8p "$0"; exit 0 ;;
    *) break ;;
  esac
done
models=("$@")
[ ${#models[@]} -gt 0 ] || models=(elephant fandisk polyhedral_complex layers_fault)
data=$src/../shared/data
[ -d "$data" ] || { echo "bench_improve: $data is absent; nothing to do"; exit 0; }

missing=()
command -v tetgen >/dev/null || missing+=(tetgen)
command -v gmsh >/dev/null || missing+=(gmsh)
[ -x /usr/bin/time ] || missing+=(time)
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ]; then
    apt-get install -y "${missing[@]}" >/dev/null || { echo "apt-get install ${missing[*]} failed"; exit 1; }
  else
    echo "bench_improve: missing ${missing[*]}; install them (apt-get install ${missing[*]})"; exit 1
  fi
fi

# The core and the test support library, then the driver (linked like bench_lattice.sh).
[ -f "$build/CMakeCache.txt" ] || cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null || exit 1
cmake --build "$build" -j2 --target fragmesh_core fragmesh_test_support >/dev/null ||
  { echo "bench_improve: building the core in $build failed"; exit 1; }
mkdir -p "$work" || exit 1
exe=$work/bench_improve
cc -O2 -std=c11 -Wall -Wextra -I"$src/Mesher/include" -I"$src/Mesher/src" -I"$src/Testing/Core" \
  "$src/Testing/Benchmarks/bench_improve.c" "$build/Testing/Core/libfragmesh_test_support.a" \
  "$build/Mesher/libfragmesh_core.a" -lgmp -lm -o "$exe" || exit 1

echo "load at start: $(cut -d' ' -f1-3 /proc/loadavg)   ($(nproc) cores; timeout ${limit} s per run)"
echo "tetgen: $(dpkg-query -W -f '${Version}' tetgen 2>/dev/null || echo ?)   gmsh: $(gmsh --version 2>&1)"
rows=()
status=0

# Wall seconds and peak RSS (MiB) of a /usr/bin/time -f "%e %M" file.
timed() { awk 'END{ if (NF >= 2) printf "%s %.0f", $(NF-1), $NF/1024; else print "- -" }' "$1"; }
for m in "${models[@]}"; do
  in=$data/$m.vtp
  [ -f "$in" ] || { echo "bench_improve: no $in"; status=1; continue; }
  vol=$(/usr/bin/python3 -c "import json,math;print(repr(math.fsum(json.load(open('$data/$m.json'))['region_volumes'])))" 2>/dev/null || echo 0)
  d=$work/$m; mkdir -p "$d"
  "$exe" export "$in" "$d/$m" || { echo "bench_improve: export of $m failed"; status=1; continue; }

  # fragmesh: gen/imp from its statistics; wall/RSS of the whole process (read + mesh).
  timeout "$limit" /usr/bin/time -o "$d/fm.time" -f "%e %M" "$exe" mesh "${fmopts[@]}" "$in" >"$d/fm.out" 2>&1
  rc=$?
  grep -E '^(options|statistics|crosscheck|MISMATCH|WARNING)' "$d/fm.out" | sed "s/^/  $m fragmesh: /"
  grep -q '^MISMATCH' "$d/fm.out" && status=1
  read -r w rss < <(timed "$d/fm.time")
  if [ $rc = 124 ]; then rows+=("$m fragmesh timeout"); else
    r=$(grep -m1 '^ROW ' "$d/fm.out" | cut -d' ' -f2-)
    [ -n "$r" ] || r="fragmesh failed(rc=$rc)"
    rows+=("$m $r $w $rss $vol")
  fi

  # TetGen: gen = total running seconds - optimization - output; imp = optimization.
  for sw in q1.414 q1.2/10; do
    tag=tetgen-p${sw}M; t=$d/${sw//[.\/]/_}; mkdir -p "$t"; cp "$d/$m.smesh" "$t/"
    timeout "$limit" /usr/bin/time -o "$t/time" -f "%e %M" tetgen -p${sw}MV "$t/$m.smesh" >"$t/log" 2>&1
    rc=$?
    if [ $rc = 124 ]; then rows+=("$m $tag timeout"); rm -f "$t/$m".1.*; continue; fi
    if [ $rc != 0 ] || [ ! -f "$t/$m.1.ele" ]; then rows+=("$m $tag failed(rc=$rc)"); continue; fi
    read -r gen imp < <(awk -F: '/^Total running seconds/{t=$2} /^Optimization seconds/{o=$2}
      /^Output seconds/{w=$2} END{printf "%.3f %.3f", t-o-w, o}' "$t/log")
    "$exe" quality tetgen "$t/$m.1" "$tag" >"$t/q.out" 2>&1
    read -r w rss < <(timed "$t/time")
    r=$(grep -m1 '^ROW ' "$t/q.out" | cut -d' ' -f2- | awk -v g="$gen" -v i="$imp" '{$(NF-1)=g; $NF=i; print}')
    rows+=("$m ${r:-$tag failed(quality)} $w $rss $vol")
    [ $keep = 1 ] || rm -f "$t/$m".1.*
  done

  # Gmsh HXT on the merged discrete surfaces: gen = 3D meshing wall - tOptimize (HXT's own
  # optimisation, which is what Mesh.Optimize drives for HXT), imp = tOptimize.
  (cd "$d" && timeout "$limit" /usr/bin/time -o gmsh.time -f "%e %M" gmsh "$m.geo" -3 -format msh2 \
     -o "$m.gmsh.msh" >gmsh.log 2>&1)
  rc=$?
  if [ $rc = 124 ]; then rows+=("$m gmsh-hxt timeout")
  elif [ $rc != 0 ] || ! grep -q EndElements "$d/$m.gmsh.msh" 2>/dev/null; then
    rows+=("$m gmsh-hxt failed(rc=$rc:$(grep -m1 -i error "$d/gmsh.log" | cut -c1-60 | tr ' ' _))")
  else
    read -r gen imp < <(awk '/tOptimize/{o=$NF} /Done meshing 3D/{sub(/.*Wall /,""); sub(/s,.*/,""); m3=$0}
      END{printf "%.3f %.3f", m3-o, o}' "$d/gmsh.log")
    "$exe" quality msh2 "$d/$m.gmsh.msh" gmsh-hxt >"$d/gq.out" 2>&1
    read -r w rss < <(timed "$d/gmsh.time")
    r=$(grep -m1 '^ROW ' "$d/gq.out" | cut -d' ' -f2- | awk -v g="$gen" -v i="$imp" '{$(NF-1)=g; $NF=i; print}')
    rows+=("$m ${r:-gmsh-hxt failed(quality)} $w $rss $vol")
    [ $keep = 1 ] || rm -f "$d/$m.gmsh.msh"
  fi
done

echo
echo "Table I (bad: min dihedral < 10 or max > 165 degrees, by fm_tet_dihedral_range/fm_dihedral_is_bad"
echo "for every mesher; forced/unforced: fragmesh's classification; vol: meshed volume / model volume)"
printf "%-19s %-16s %8s %8s %7s %6s %6s %6s %7s %7s %7s %8s %8s %8s %7s\n" model mesher Vtx Tet \
  "bad bef" after forced unforc "min dih" "max dih" vol "gen s" "imp s" "wall s" "RSS MiB"
for line in "${rows[@]}"; do
  set -- $line
  if [ $# -lt 15 ] || ! [[ "$3" =~ ^[0-9]+$ ]]; then printf "%-19s %-16s %s\n" "$1" "$2" "${*:3}"; continue; fi
  # model mesher vtx tets before after forced min max volume gen imp wall rss modelvol
  unforced=-; [ "$7" != - ] && unforced=$(( $6 - $7 ))
  ratio=$(awk -v a="${10}" -v b="${15}" 'BEGIN{ if (b > 0) printf "%.6f", a/b; else print "-" }')
  printf "%-19s %-16s %8s %8s %7s %6s %6s %6s %7s %7s %7s %8s %8s %8s %7s\n" "$1" "$2" "$3" "$4" "$5" \
    "$6" "$7" "$unforced" "$8" "$9" "$ratio" "${11}" "${12}" "${13}" "${14}"
done
echo "load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
exit $status

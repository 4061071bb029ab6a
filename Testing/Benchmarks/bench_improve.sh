#!/bin/bash
# Issue 6's Table I: fragmesh (fm_options_default) against tetgen -pq1.414M, tetgen -pq1.2/10M
# and Gmsh HXT (Mesh.Algorithm3D=10, Mesh.Optimize=1, the surface merged as discrete
# surfaces) on the same input in the same run; the quality of every mesh is measured by the
# core's own function (bench_improve quality), and every mesh goes through the same independent
# checkers (../shared/tools/unforced_bad.py: unforced bad tets and their smallest dihedral;
# verify_mesh.py: validity and conformity, and for fragmesh boundary and region volumes too).
# Not part of the test run.
#   Testing/Benchmarks/bench_improve.sh [--build DIR] [--workdir DIR] [--timeout S]
#                                       [--lattice K] [--spacing REL] [--keep] [MODEL ...]
# MODEL: a name in ../shared/data or a path to a .vtp with its .json beside it (Data/*.vtp).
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
tools=$src/../shared/tools
[ -d "$data" ] || { echo "bench_improve: $data is absent; nothing to do"; exit 0; }
[ -f "$tools/unforced_bad.py" ] && [ -f "$tools/verify_mesh.py" ] ||
  { echo "bench_improve: the checkers of $tools are absent"; exit 1; }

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

# Wall seconds, peak RSS (MiB) and CPU seconds (user + system) of a /usr/bin/time -f
# "%e %M %U %S" file: the machine is shared, so the CPU time is the figure to compare.
timed() { awk 'END{ if (NF >= 4) printf "%s %.0f %.2f", $(NF-3), $(NF-2)/1024, $(NF-1)+$NF; else print "- - -" }' "$1"; }
tf="%e %M %U %S"
# The independent checkers on one mesh: "unforced min_unforced_dihedral check".
# min_unforced_dihedral: the smallest dihedral of the tets no sharp input feature excuses:
# that of the unexcused bad tets when there are any, else the mesh's smallest when no tet is
# excused, else only its bound (">=10": every unexcused tet is good).
# check: "ok" when every verify_mesh.py check asked for holds, else the failing ones.
checked() { # MODEL.vtp MESH.vtu [MODEL.json BOUNDARY.vtp: also boundary and regions]
  local u v
  u=$(/usr/bin/python3 "$tools/unforced_bad.py" "$1" "$2" 2>/dev/null | tail -1)
  if [ -n "${3:-}" ]; then v=$(/usr/bin/python3 "$tools/verify_mesh.py" "$1" "$2" --json "$3" --boundary "$4" --quiet 2>/dev/null | tail -1)
  else v=$(/usr/bin/python3 "$tools/verify_mesh.py" "$1" "$2" --quiet 2>/dev/null | tail -1); fi
  /usr/bin/python3 -c '
import json, sys
try: u = json.loads(sys.argv[1])
except ValueError: u = {}
try: v = json.loads(sys.argv[2])
except ValueError: v = {}
keys = ["valid", "conforming"] + (["boundary", "regions"] if sys.argv[3] else [])
bad = [k for k in keys if not v.get(k)]
m = u.get("min_dihedral_unexcused")
if m is not None: m = "%.2f" % m
elif u.get("excused") == 0 and u.get("min_dihedral") is not None: m = "%.2f" % u["min_dihedral"]
elif u: m = ">=10"
else: m = "-"
print(u.get("unexcused", "-"), m, ",".join(bad) or "ok")
' "$u" "$v" "${3:-}"
}
for m in "${models[@]}"; do
  if [[ "$m" == *.vtp ]]; then in=$m; sidecar=${m%.vtp}.json; m=$(basename "$m" .vtp)
  else in=$data/$m.vtp; sidecar=$data/$m.json; fi
  [ -f "$in" ] || { echo "bench_improve: no $in"; status=1; continue; }
  vol=$(/usr/bin/python3 -c "import json,math;print(repr(math.fsum(json.load(open('$sidecar'))['region_volumes'])))" 2>/dev/null || echo 0)
  d=$work/$m; mkdir -p "$d"
  "$exe" export "$in" "$d/$m" || { echo "bench_improve: export of $m failed"; status=1; continue; }

  # fragmesh: gen/imp from its statistics; wall/RSS/CPU of the whole process (read + mesh).
  timeout "$limit" /usr/bin/time -o "$d/fm.time" -f "$tf" "$exe" mesh "${fmopts[@]}" --vtu "$d/fm.vtu" --boundary "$d/fm.boundary.vtp" "$in" >"$d/fm.out" 2>&1
  rc=$?
  grep -E '^(options|statistics|crosscheck|MISMATCH|WARNING)' "$d/fm.out" | sed "s/^/  $m fragmesh: /"
  grep -q '^MISMATCH' "$d/fm.out" && status=1
  read -r w rss cpu < <(timed "$d/fm.time")
  if [ $rc = 124 ]; then rows+=("$m fragmesh timeout"); else
    r=$(grep -m1 '^ROW ' "$d/fm.out" | cut -d' ' -f2-)
    if [ -n "$r" ] && [ -f "$d/fm.vtu" ]; then
      rows+=("$m $r $w $rss $vol $cpu $(checked "$in" "$d/fm.vtu" "$sidecar" "$d/fm.boundary.vtp")")
    else rows+=("$m fragmesh failed(rc=$rc)"); fi
    [ $keep = 1 ] || rm -f "$d/fm.vtu" "$d/fm.boundary.vtp"
  fi

  # TetGen: gen = total running seconds - optimization - output; imp = optimization.
  for sw in q1.414 q1.2/10; do
    tag=tetgen-p${sw}M; t=$d/${sw//[.\/]/_}; mkdir -p "$t"; cp "$d/$m.smesh" "$t/"
    timeout "$limit" /usr/bin/time -o "$t/time" -f "$tf" tetgen -p${sw}MV "$t/$m.smesh" >"$t/log" 2>&1
    rc=$?
    if [ $rc = 124 ]; then rows+=("$m $tag timeout"); rm -f "$t/$m".1.*; continue; fi
    if [ $rc != 0 ] || [ ! -f "$t/$m.1.ele" ]; then rows+=("$m $tag failed(rc=$rc)"); continue; fi
    read -r gen imp < <(awk -F: '/^Total running seconds/{t=$2} /^Optimization seconds/{o=$2}
      /^Output seconds/{w=$2} END{printf "%.3f %.3f", t-o-w, o}' "$t/log")
    "$exe" quality tetgen "$t/$m.1" "$tag" "$t/mesh.vtu" >"$t/q.out" 2>&1
    read -r w rss cpu < <(timed "$t/time")
    r=$(grep -m1 '^ROW ' "$t/q.out" | cut -d' ' -f2- | awk -v g="$gen" -v i="$imp" '{$(NF-1)=g; $NF=i; print}')
    rows+=("$m ${r:-$tag failed(quality)} $w $rss $vol $cpu $(checked "$in" "$t/mesh.vtu")")
    [ $keep = 1 ] || rm -f "$t/$m".1.* "$t/mesh.vtu"
  done

  # Gmsh HXT on the merged discrete surfaces: gen = 3D meshing wall - tOptimize (HXT's own
  # optimisation, which is what Mesh.Optimize drives for HXT), imp = tOptimize.
  (cd "$d" && timeout "$limit" /usr/bin/time -o gmsh.time -f "$tf" gmsh "$m.geo" -3 -format msh2 \
     -o "$m.gmsh.msh" >gmsh.log 2>&1)
  rc=$?
  if [ $rc = 124 ]; then rows+=("$m gmsh-hxt timeout")
  elif [ $rc != 0 ] || ! grep -q EndElements "$d/$m.gmsh.msh" 2>/dev/null; then
    rows+=("$m gmsh-hxt failed(rc=$rc:$(grep -m1 -i error "$d/gmsh.log" | cut -c1-60 | tr ' ' _))")
  else
    read -r gen imp < <(awk '/tOptimize/{o=$NF} /Done meshing 3D/{sub(/.*Wall /,""); sub(/s,.*/,""); m3=$0}
      END{printf "%.3f %.3f", m3-o, o}' "$d/gmsh.log")
    "$exe" quality msh2 "$d/$m.gmsh.msh" gmsh-hxt "$d/gmsh.vtu" >"$d/gq.out" 2>&1
    read -r w rss cpu < <(timed "$d/gmsh.time")
    r=$(grep -m1 '^ROW ' "$d/gq.out" | cut -d' ' -f2- | awk -v g="$gen" -v i="$imp" '{$(NF-1)=g; $NF=i; print}')
    rows+=("$m ${r:-gmsh-hxt failed(quality)} $w $rss $vol $cpu $(checked "$in" "$d/gmsh.vtu")")
    [ $keep = 1 ] || rm -f "$d/$m.gmsh.msh" "$d/gmsh.vtu"
  fi
done

echo
echo "Table I (bad: min dihedral < 10 or max > 165 degrees, by fm_tet_dihedral_range/fm_dihedral_is_bad"
echo "for every mesher; forced/unforc: fragmesh's own classification; chk unf / chk min: the bad tets"
echo "no sharp input feature excuses and their smallest dihedral, by shared/tools/unforced_bad.py on"
echo "every mesher's output (chk min \">=10\": no unexcused bad tet, some excused ones); check:"
echo "verify_mesh.py (valid, conforming; fragmesh also boundary, with its constrained triangles, and"
echo "regions against the sidecar: the peers' output carries no regions); share: bad after / tets;"
echo "vol: meshed volume / model volume; cpu s: user + system of the whole process)"
printf "%-19s %-16s %8s %8s %7s %6s %6s %6s %7s %7s %7s %8s %7s %7s %7s %8s %8s %8s %7s %5s\n" model mesher Vtx Tet \
  "bad bef" after forced unforc "chk unf" "chk min" "min dih" "max dih" share vol check "gen s" "imp s" \
  "cpu s" "wall s" RSS
declare -A tets_of cpu_of
for line in "${rows[@]}"; do
  set -- $line
  if [ $# -lt 19 ] || ! [[ "$3" =~ ^[0-9]+$ ]]; then printf "%-19s %-16s %s\n" "$1" "$2" "${*:3}"; continue; fi
  # model mesher vtx tets before after forced min max volume gen imp wall rss modelvol cpu
  # chk_unforced chk_min check
  unforced=-; [ "$7" != - ] && unforced=$(( $6 - $7 ))
  ratio=$(awk -v a="${10}" -v b="${15}" 'BEGIN{ if (b > 0) printf "%.6f", a/b; else print "-" }')
  share=$(awk -v a="$6" -v b="$4" 'BEGIN{ if (b > 0) printf "%.1e", a/b; else print "-" }')
  printf "%-19s %-16s %8s %8s %7s %6s %6s %6s %7s %7s %7s %8s %7s %7s %7s %8s %8s %8s %7s %5s\n" "$1" "$2" "$3" "$4" "$5" \
    "$6" "$7" "$unforced" "${17}" "${18}" "$8" "$9" "$share" "$ratio" "${19}" "${11}" "${12}" "${16}" "${13}" "${14}"
  tets_of["$1 $2"]=$4; cpu_of["$1 $2"]=${16}
done
echo
echo "Same-run ratios, fragmesh / peer: tets, CPU seconds of the whole process"
for m in "${models[@]}"; do
  m=$(basename "$m" .vtp)
  [ -n "${tets_of["$m fragmesh"]:-}" ] || continue
  for peer in tetgen-pq1.414M tetgen-pq1.2/10M gmsh-hxt; do
    [ -n "${tets_of["$m $peer"]:-}" ] || continue
    awk -v m="$m" -v p="$peer" -v a="${tets_of["$m fragmesh"]}" -v b="${tets_of["$m $peer"]}" \
      -v c="${cpu_of["$m fragmesh"]}" -v e="${cpu_of["$m $peer"]}" \
      'BEGIN{ printf "%-19s %-16s tets %.2f  cpu %s\n", m, p, a/b, (e > 0 ? sprintf("%.2f", c/e) : "-") }'
  done
done
echo "load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
exit $status

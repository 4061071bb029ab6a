#!/usr/bin/env bash
# bench_delaunay.sh -- fragmesh-delaunay against TetGen's plain Delaunay on the same files.
#
#   bench_delaunay.sh [--quick] [--sizes LIST] [--driver PATH] [--workdir DIR] [--keep]
#                     [--validate-all]
#
# Cases (LIST is comma-separated, default all):
#   u1e5  10^5 uniform random points in the unit cube
#   u1e6  10^6 uniform random points
#   u4e6  4*10^6 uniform random points
#   lat   the 100^3 integer lattice (maximally degenerate: every cube cospherical)
#   sph   10^6 points on the unit sphere (all nearly cospherical)
# --quick is --sizes u1e5.
#
# Each case runs `fragmesh-delaunay IN OUT` and `tetgen -VF IN` (plain Delaunay, no .face
# or .edge output, so both write a .node and an .ele) under /usr/bin/time -v, which gives
# the whole process's wall time and peak RSS; the Delaunay step's seconds come from each
# program's own report. The u1e5 case is then validated with ../shared/tools/
# check_delaunay.py against tetgen's .ele (the tetrahedralization of points in general
# position is unique). --validate-all also checks every other case (orientation and face
# sharing; the lattice's hull volume 99^3) but not against tetgen's, which need not agree
# on degenerate input.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
sizes=all
driver=
workdir=${TMPDIR:-/tmp}/fragmesh-bench
keep=0
validate_all=0
while [ $# -gt 0 ]; do
  case $1 in
    --quick) sizes=u1e5 ;;
    --sizes) sizes=$2; shift ;;
    --driver) driver=$2; shift ;;
    --workdir) workdir=$2; shift ;;
    --keep) keep=1 ;;
    --validate-all) validate_all=1 ;;
    -h|--help) sed -n '2,21p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench_delaunay.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done
[ "$sizes" = all ] && sizes=u1e5,u1e6,u4e6,lat,sph

# The tools: tetgen and GNU time from Debian, installed when missing and we are root.
missing=()
command -v tetgen >/dev/null || missing+=(tetgen)
[ -x /usr/bin/time ] || missing+=(time)
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ]; then
    apt-get install -y "${missing[@]}" >/dev/null || { apt-get update >/dev/null && apt-get install -y "${missing[@]}" >/dev/null; }
  else
    echo "bench_delaunay.sh: missing ${missing[*]}; install them (apt-get install ${missing[*]})" >&2
    exit 1
  fi
fi

if [ -z "$driver" ]; then
  for candidate in "$repo/build/bin/fragmesh-delaunay" "$repo/../build-bench/bin/fragmesh-delaunay"; do
    if [ -x "$candidate" ]; then driver=$candidate; break; fi
  done
fi
if [ -z "$driver" ] || [ ! -x "$driver" ]; then
  echo "bench_delaunay.sh: no fragmesh-delaunay found; build it and pass --driver PATH" >&2
  exit 1
fi
checker=$repo/../shared/tools/check_delaunay.py

mkdir -p "$workdir"
gen=$workdir/gen_points
if [ ! -x "$gen" ] || [ "$here/gen_points.c" -nt "$gen" ]; then
  cc -O2 -std=c11 -Wall -Wextra -o "$gen" "$here/gen_points.c" -lm
fi

# Prints the named field of a /usr/bin/time -v report.
time_field() { sed -n "s/^[[:space:]]*$2: //p" "$1" | tail -n 1; }
# m:ss.xx or h:mm:ss -> seconds
to_seconds() { awk -F: '{ s = 0; for (i = 1; i <= NF; i++) s = s * 60 + $i; printf "%.3f", s }' <<<"$1"; }

generate() { # case file
  local c=$1 f=$2
  [ -s "$f" ] && return 0
  case $c in
    u1e5) "$gen" uniform 100000 1 "$f" ;;
    u1e6) "$gen" uniform 1000000 2 "$f" ;;
    u4e6) "$gen" uniform 4000000 3 "$f" ;;
    lat) "$gen" lattice 100 "$f" ;;
    sph) "$gen" sphere 1000000 4 "$f" ;;
    *) echo "bench_delaunay.sh: unknown case '$c'" >&2; exit 2 ;;
  esac
}

rows=()       # table rows
ratios=()     # ratio rows
failures=0
validation=()
IFS=, read -r -a cases <<<"$sizes"
for c in "${cases[@]}"; do
  in=$workdir/$c.node
  generate "$c" "$in"
  npts=$(head -n 1 "$in" | awk '{ print $1 }')
  echo "== $c: $npts points" >&2

  # fragmesh
  set +e
  /usr/bin/time -v "$driver" "$in" "$workdir/$c.fm" >"$workdir/$c.fm.log" 2>"$workdir/$c.fm.time"
  fm_rc=$?
  # tetgen writes IN's base name with .1.node/.1.ele
  /usr/bin/time -v tetgen -VF "$in" >"$workdir/$c.tg.log" 2>"$workdir/$c.tg.time"
  tg_rc=$?
  set -e
  if [ $fm_rc -ne 0 ]; then
    echo "fragmesh-delaunay failed on $c (exit $fm_rc):" >&2; tail -n 5 "$workdir/$c.fm.time" >&2
    failures=$((failures + 1))
  fi
  if [ $tg_rc -ne 0 ]; then
    echo "tetgen failed on $c (exit $tg_rc)" >&2; tail -n 5 "$workdir/$c.tg.log" >&2
  fi

  fm_wall=$(to_seconds "$(time_field "$workdir/$c.fm.time" 'Elapsed (wall clock) time (h:mm:ss or m:ss)')")
  fm_rss=$(time_field "$workdir/$c.fm.time" 'Maximum resident set size (kbytes)')
  fm_tets=$(sed -n 's/^tets: //p' "$workdir/$c.fm.log")
  # TetGen's "Delaunay seconds" is clock(), i.e. CPU time: compare with our CPU seconds
  # (the wall seconds of a shared machine measure the other users too).
  fm_del=$(sed -n 's/^delaunay cpu seconds: //p' "$workdir/$c.fm.log")
  [ -n "$fm_del" ] || fm_del=$(sed -n 's/^delaunay seconds: //p' "$workdir/$c.fm.log")
  fm_cpu=$(awk -F': ' '/User time \(seconds\)|System time \(seconds\)/ { s += $2 } END { print s + 0 }' "$workdir/$c.fm.time")
  fm_exact=$(awk '/^orient3d calls/ { o = $5 } /^insphere calls/ { i = $5 } /^perturbed/ { p = $2 }
                  END { printf "o%s/i%s/p%s", o, i, p }' "$workdir/$c.fm.log")
  tg_wall=$(to_seconds "$(time_field "$workdir/$c.tg.time" 'Elapsed (wall clock) time (h:mm:ss or m:ss)')")
  tg_rss=$(time_field "$workdir/$c.tg.time" 'Maximum resident set size (kbytes)')
  tg_tets=$(sed -n 's/^[[:space:]]*Mesh tetrahedra: //p' "$workdir/$c.tg.log")
  tg_del=$(sed -n 's/^Delaunay seconds:[[:space:]]*//p' "$workdir/$c.tg.log")
  tg_cpu=$(awk -F': ' '/User time \(seconds\)|System time \(seconds\)/ { s += $2 } END { print s + 0 }' "$workdir/$c.tg.time")

  row() { # tool tets wall delaunay rss_kib extra
    awk -v c="$c" -v n="$npts" -v tool="$1" -v t="${2:-0}" -v w="${3:-0}" -v d="${4:-0}" -v r="${5:-0}" -v x="$6" 'BEGIN {
      printf "%-5s %8d %-9s %9d %8.2f %8.2f %10.0f %10.0f %9.1f %7.1f  %s\n", c, n, tool, t, w, d,
        (d > 0 ? t / d : 0), (w > 0 ? t / w : 0), r / 1024, (t > 0 ? r * 1024 / t : 0), x }'
  }
  rows+=("$(row fragmesh "$fm_tets" "$fm_wall" "$fm_del" "$fm_rss" "$fm_exact")")
  rows+=("$(row tetgen "$tg_tets" "$tg_wall" "$tg_del" "$tg_rss" "")")
  ratios+=("$(awk -v c="$c" -v fw="${fm_wall:-0}" -v tw="${tg_wall:-0}" -v fd="${fm_del:-0}" -v td="${tg_del:-0}" \
      -v fc="${fm_cpu:-0}" -v tc="${tg_cpu:-0}" \
      -v fr="${fm_rss:-0}" -v tr="${tg_rss:-0}" -v ft="${fm_tets:-0}" -v tt="${tg_tets:-0}" 'BEGIN {
      printf "%-5s  wall %5.2f   cpu %5.2f   delaunay %5.2f   peak RSS %5.2f   bytes/tet %5.2f   tets %d vs %d\n", c,
        (tw > 0 ? fw / tw : 0), (tc > 0 ? fc / tc : 0), (td > 0 ? fd / td : 0), (tr > 0 ? fr / tr : 0),
        (tr > 0 && ft > 0 && tt > 0 ? (fr / ft) / (tr / tt) : 0), ft, tt }')")

  # Validation: ours against tetgen's on the general-position case, structure elsewhere.
  if [ -f "$checker" ] && [ $fm_rc -eq 0 ]; then
    ref=
    extra=()
    case $c in
      u1e5) ref=$workdir/$c.1.ele ;;
      lat) extra=(--hull-volume 970299) ;;
    esac
    if [ "$c" = u1e5 ] || [ $validate_all = 1 ]; then
      set +e
      result=$(/usr/bin/python3 "$checker" "$workdir/$c.fm.node" "$workdir/$c.fm.ele" $ref "${extra[@]}" 2>&1)
      vrc=$?
      set -e
      validation+=("$c: $result")
      [ $vrc -eq 0 ] || failures=$((failures + 1))
    fi
  elif [ "$c" = u1e5 ] && [ ! -f "$checker" ]; then
    validation+=("$c: not validated: $checker is absent")
  fi
  if [ $keep = 0 ]; then
    rm -f "$workdir/$c.fm.node" "$workdir/$c.fm.ele" "$workdir/$c.1.node" "$workdir/$c.1.ele"
  fi
done

echo
echo "fragmesh-delaunay: $driver"
echo "tetgen: $(command -v tetgen) (tetgen -VF, plain Delaunay)"
echo "wall = whole process (/usr/bin/time -v), cpu = its user + system seconds, delaunay = the"
echo "program's own Delaunay CPU seconds (tetgen's are clock(); fragmesh's 'delaunay cpu seconds'),"
echo "tets/s over each, peak RSS of the whole process, bytes/tet = peak RSS / tets;"
echo "exact = orient3d / insphere calls that took the exact path, and perturbed zeros."
printf "%-5s %8s %-9s %9s %8s %8s %10s %10s %9s %7s  %s\n" case points tool tets "wall s" "del s" \
  "tets/s del" "tets/s wall" "RSS MiB" "B/tet" "exact"
for r in "${rows[@]}"; do echo "$r"; done
echo
echo "ratio fragmesh / tetgen (below 1: fragmesh is faster or smaller):"
for r in "${ratios[@]}"; do echo "$r"; done
if [ ${#validation[@]} -gt 0 ]; then
  echo
  echo "validation (check_delaunay.py):"
  for v in "${validation[@]}"; do echo "$v"; done
fi
exit $(( failures > 0 ? 1 : 0 ))

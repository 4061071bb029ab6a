#!/usr/bin/env bash
# bench_recovery.sh -- the constrained mesh of fragment models: fragmesh against TetGen on
# the same input, in the same run.
#
#   bench_recovery.sh [--models "LIST"|all] [--data DIR] [--build DIR] [--repeat N]
#                     [--timeout S] [--workdir DIR] [--keep]
#
# --models   space-separated model names of the data folder (default: "elephant fandisk
#            polyhedral_complex layers_fault"); `all` = every model whose sidecar kind is not bad.
# --data     the folder of the models' .vtp and .json (default ../shared/data; Data/ holds the
#            project's own models, e.g. the stress classes of Data/make_stress_models.py).
# --build    the CMake build folder holding Mesher/libfragmesh_core.a and
#            Testing/Core/libfragmesh_test_support.a (default: the repo's build/).
# --repeat   runs per measurement (default 3); medians are reported.
# --timeout  seconds allowed to each process (default 300); a model that runs out is reported.
# --workdir  where the .smesh and tetgen's output go (default $TMPDIR/fragmesh-rbench).
#
# Per model: bench_recovery (compiled here with cc) meshes the .vtp with fm_mesh_build
# (no lattice, no improvement) N times and writes the model as a TetGen .smesh with one
# region point per region. tetgen then meshes that .smesh three ways: `-pMAV` (writes
# .node/.ele/.face/.edge), `-pMAVNEF` (writes nothing) and `-pMAVNEF -O0` (no mesh
# optimisation either, like our run). Every process runs under /usr/bin/time -v (wall time,
# peak RSS), N times. tetgen's mesh (.ele with region attributes, from -pMAV) is then
# checked against the model's JSON: every tet has a region, the region count, and each
# region's volume (relative error), which proves the .smesh holds the model and right
# region points. Our own mesh's region volumes are compared with the JSON too.
# Exit status 1 when fragmesh fails or times out on a model, or a check fails (tetgen failing
# on a model fails its check).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
data=$repo/../shared/data
models="elephant fandisk polyhedral_complex layers_fault"
build=$repo/build
repeat=3
limit=300
workdir=${TMPDIR:-/tmp}/fragmesh-rbench
keep=0
while [ $# -gt 0 ]; do
  case $1 in
    --models) models=$2; shift ;;
    --data) data=$(cd "$2" && pwd); shift ;;
    --build) build=$2; shift ;;
    --repeat) repeat=$2; shift ;;
    --timeout) limit=$2; shift ;;
    --workdir) workdir=$2; shift ;;
    --keep) keep=1 ;;
    -h|--help) sed -n '2,28p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench_recovery.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done
case $repeat in ''|*[!0-9]*|0) echo "bench_recovery.sh: --repeat needs a positive integer" >&2; exit 2 ;; esac
case $limit in ''|*[!0-9]*|0) echo "bench_recovery.sh: --timeout needs a positive integer" >&2; exit 2 ;; esac

if [ ! -d "$data" ]; then
  echo "bench_recovery.sh: $data is absent; nothing to benchmark" >&2
  exit 0
fi
if [ "$models" = all ]; then
  models=
  for j in "$data"/*.json; do
    grep -q '"kind": *"bad"' "$j" || models="$models $(basename "$j" .json)"
  done
fi

# The tools: tetgen and GNU time from Debian, installed when missing and we are root.
missing=()
command -v tetgen >/dev/null || missing+=(tetgen)
[ -x /usr/bin/time ] || missing+=(time)
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ]; then
    apt-get install -y "${missing[@]}" >/dev/null || { apt-get update >/dev/null && apt-get install -y "${missing[@]}" >/dev/null; }
  else
    echo "bench_recovery.sh: missing ${missing[*]}; install them (apt-get install ${missing[*]})" >&2
    exit 1
  fi
fi

core=$build/Mesher/libfragmesh_core.a
support=$build/Testing/Core/libfragmesh_test_support.a
if [ ! -f "$core" ] || [ ! -f "$support" ]; then
  echo "bench_recovery.sh: $core or $support missing; build the project (cmake --build DIR) and pass --build DIR" >&2
  exit 1
fi
mkdir -p "$workdir"
bench=$workdir/bench_recovery
if [ ! -x "$bench" ] || [ "$here/bench_recovery.c" -nt "$bench" ] || [ "$core" -nt "$bench" ] ||
   [ "$support" -nt "$bench" ] || [ "$repo/Testing/Core/support_vtp_reader.c" -nt "$bench" ]; then
  cc -O2 -std=c11 -Wall -Wextra -Wpedantic -I"$repo/Mesher/include" -I"$repo/Testing/Core" \
    -o "$bench" "$here/bench_recovery.c" "$support" "$core" -lgmp -lm
fi

# Prints the named field of a /usr/bin/time -v report.
time_field() { sed -n "s/^[[:space:]]*$2: //p" "$1" | tail -n 1; }
# m:ss.xx or h:mm:ss -> seconds
to_seconds() { awk -F: '{ s = 0; for (i = 1; i <= NF; i++) s = s * 60 + $i; printf "%.3f", s }' <<<"$1"; }
wall_of() { to_seconds "$(time_field "$1" 'Elapsed (wall clock) time (h:mm:ss or m:ss)')"; }
rss_of() { time_field "$1" 'Maximum resident set size (kbytes)'; }
# The median of the numbers given as arguments.
median() { printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END { if (NR == 0) print 0;
  else if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
# The largest of the numbers given as arguments.
largest() { printf '%s\n' "$@" | sort -g | tail -n 1; }
# A "Name seconds:  x" line of tetgen -V.
tg_seconds() { sed -n "s/^[[:space:]]*$2 seconds:[[:space:]]*//p" "$1" | head -n 1; }
tg_count() { sed -n "s/^[[:space:]]*$2:[[:space:]]*//p" "$1" | head -n 1; }

# Region volumes of tetgen's mesh against the sidecar. Prints one line:
# "tets T regions R/expected unassigned U nonpositive N maxrel E" and exits 1 on a mismatch.
check_tetgen_mesh() { # base json
  /usr/bin/python3 - "$1" "$2" <<'EOF'
import json, math, sys
import numpy as np
base, sidecar = sys.argv[1], json.load(open(sys.argv[2]))
def rows(path):
    with open(path) as f:
        lines = [l.split('#')[0].split() for l in f]
    return [l for l in lines if l]
node = rows(base + '.node')
n = int(node[0][0])
first = int(node[1][0])
xyz = np.array([[float(v) for v in l[1:4]] for l in node[1:n + 1]])
ele = rows(base + '.ele')
nt, nattr = int(ele[0][0]), int(ele[0][2])
if nattr < 1:
    print('no region attribute in the .ele (was -A given?)'); sys.exit(1)
e = np.array([[int(v) for v in l[1:5]] for l in ele[1:nt + 1]]) - first
attr = np.array([int(float(l[5])) for l in ele[1:nt + 1]])
p = xyz - 0.5 * (xyz.min(axis=0) + xyz.max(axis=0))
a, b, c, d = (p[e[:, k]] for k in range(4))
vol = np.einsum('ij,ij->i', b - a, np.cross(c - a, d - a)) / 6.0
expected = sidecar['region_volumes']
R = len(expected)
unassigned = int(np.sum((attr < 1) | (attr > R)))
found = sorted(set(attr.tolist()))
rel = 0.0
for r in range(R):
    v = math.fsum(vol[attr == r + 1].tolist())
    rel = max(rel, abs(v - expected[r]) / abs(expected[r]))
nonpos = int(np.sum(vol <= 0))
print('tets %d regions %d/%d unassigned %d nonpositive %d maxrel %.2e'
      % (nt, len(found), R, unassigned, nonpos, rel))
ok = unassigned == 0 and len(found) == R == sidecar['n_regions'] and rel <= 1e-9
sys.exit(0 if ok else 1)
EOF
}

# Our mesh's region volumes (printed by bench_recovery) against the sidecar.
check_our_volumes() { # log json
  /usr/bin/python3 - "$1" "$2" <<'EOF'
import json, re, sys
vols = {}
for line in open(sys.argv[1]):
    m = re.match(r'region (\d+) volume: (\S+)', line)
    if m:
        vols[int(m.group(1))] = float(m.group(2))
expected = json.load(open(sys.argv[2]))['region_volumes']
rel = max((abs(vols.get(r, 0.0) - v) / abs(v) for r, v in enumerate(expected)), default=0.0)
print('regions %d/%d maxrel %.2e' % (len(vols), len(expected), rel))
sys.exit(0 if len(vols) == len(expected) and rel <= 1e-9 else 1)
EOF
}

echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)   ($(nproc) cores, repeat $repeat)"
rows=()
stages=()
ratios=()
checks=()
failed=()
failures=0
for m in $models; do
  vtp=$data/$m.vtp
  json=$data/$m.json
  if [ ! -f "$vtp" ] || [ ! -f "$json" ]; then
    echo "bench_recovery.sh: $m: no $vtp (or its .json); skipped" >&2
    continue
  fi
  echo "== $m" >&2
  # tetgen reads a dot in the base name as an iteration number (a.003.smesh -> a.4.ele).
  stem=${m//./_}
  w=$workdir/$stem
  rm -f "$w".1.node "$w".1.ele "$w".1.face "$w".1.edge

  # fragmesh: the internal times (median of N runs in one process), and the .smesh.
  set +e
  timeout "$limit" "$bench" "$vtp" --smesh "$w.smesh" --repeat "$repeat" >"$w.fm.log" 2>"$w.fm.err"
  rc=$?
  set -e
  if [ $rc -ne 0 ]; then
    if [ $rc = 124 ]; then why="timed out after ${limit}s (bench_recovery --repeat $repeat)"
    else why="exit $rc: $(head -c 300 "$w.fm.err")"; fi
    echo "fragmesh failed on $m: $why" >&2
    failed+=("$(printf '%-18s fragmesh FAILED: %s' "$m" "$why")")
    failures=$((failures + 1))
    continue
  fi
  field() { sed -n "s/^$1: //p" "$w.fm.log" | head -n 1; }
  fm_points=$(field points); fm_tets=$(field tets); fm_steiner=$(field 'steiner total')
  fm_kinds="e$(field 'steiner edge')/f$(field 'steiner face')/v$(field 'steiner volume')"
  fm_stage() { sed -n "s/^seconds $1: median \([^ ]*\) min .*/\1/p" "$w.fm.log"; }
  fm_total=$(fm_stage total)
  fm_cpu=$(fm_stage cpu)
  fm_min=$(sed -n 's/^seconds total: median [^ ]* min //p' "$w.fm.log")
  fm_exact=$(awk '/^orient3d calls/ { o = $5 } /^insphere calls/ { i = $5 } /^other calls/ { x = $5 }
                  /^perturbed/ { p = $2 } END { printf "o%s/i%s/x%s/p%s", o, i, x, p }' "$w.fm.log")

  # Whole processes: fragmesh (read .vtp + mesh, one run, no output file), tetgen three ways.
  fm_walls=(); fm_rsss=()
  tg_walls=(); tg_rsss=(); tg_totals=()
  tn_walls=(); tn_rsss=(); tn_totals=()
  to_walls=(); to_rsss=(); to_totals=()
  tg_rc=0
  for ((i = 0; i < repeat; i++)); do
    timeout "$limit" /usr/bin/time -v "$bench" "$vtp" --repeat 1 >/dev/null 2>"$w.fm.time" || true
    fm_walls+=("$(wall_of "$w.fm.time")"); fm_rsss+=("$(rss_of "$w.fm.time")")
    for variant in tg tn to; do
      case $variant in
        tg) flags=(-pMAV) ;;
        tn) flags=(-pMAVNEF) ;;
        to) flags=(-pMAVNEF -O0) ;;
      esac
      set +e
      (cd "$workdir" && timeout "$limit" /usr/bin/time -v tetgen "${flags[@]}" "$stem.smesh") >"$w.$variant.log" 2>"$w.$variant.time"
      rc=$?
      set -e
      if [ $rc -ne 0 ]; then
        tg_rc=$rc
        echo "tetgen ${flags[*]} failed on $m (exit $rc):" >&2; tail -n 5 "$w.$variant.log" >&2
        continue
      fi
      # tetgen's mesh seconds: its total minus the writing of the output.
      t=$(awk -v a="$(tg_seconds "$w.$variant.log" 'Total running')" -v b="$(tg_seconds "$w.$variant.log" Output)" \
          'BEGIN { printf "%.6f", a - b }')
      eval "${variant}_walls+=(\"\$(wall_of \"\$w.\$variant.time\")\")"
      eval "${variant}_rsss+=(\"\$(rss_of \"\$w.\$variant.time\")\")"
      eval "${variant}_totals+=(\"\$t\")"
    done
  done
  fm_wall=$(median "${fm_walls[@]}"); fm_rss=$(largest "${fm_rsss[@]}")

  row() { # tool points tets steiner mesh_s wall_s rss_kib extra
    awk -v c="$m" -v tool="$1" -v p="${2:-0}" -v t="${3:-0}" -v s="${4:-0}" -v ms="${5:-0}" \
        -v w="${6:-0}" -v r="${7:-0}" -v x="$8" 'BEGIN {
      printf "%-18s %-22s %8d %8d %7d %9.3f %9.3f %9.1f  %s\n", c, tool, p, t, s, ms, w, r / 1024, x }'
  }
  rows+=("$(row fragmesh "$fm_points" "$fm_tets" "$fm_steiner" "$fm_cpu" "$fm_wall" "$fm_rss" \
           "steiner $fm_kinds, local $(field 'local retriangulation'), exact $fm_exact, internal wall ${fm_total}s (min ${fm_min}s)")")
  tg_steiner=; tn_total=0; tn_wall=0; tn_rss=0
  for variant in tg tn to; do
    eval "n=\${#${variant}_totals[@]}"
    [ "$n" -gt 0 ] || continue
    log=$w.$variant.log
    points=$(tg_count "$log" 'Mesh points'); tets=$(tg_count "$log" 'Mesh tetrahedra')
    inputs=$(tg_count "$log" 'Input points')
    steiner=$((points - inputs))
    kinds=$(sed -n 's/^[[:space:]]*Steiner points \([a-z ]*\):[[:space:]]*\([0-9]*\)/\1 \2/p' "$log" | paste -sd, -)
    eval "total=\$(median \"\${${variant}_totals[@]}\")"
    eval "wall=\$(median \"\${${variant}_walls[@]}\")"
    eval "rss=\$(largest \"\${${variant}_rsss[@]}\")"
    case $variant in
      tg) tool="tetgen -pMAV" ;;
      tn) tool="tetgen -pMAVNEF"; tn_total=$total; tn_wall=$wall; tn_rss=$rss ;;
      to) tool="tetgen -pMAVNEF -O0" ;;
    esac
    if [ "$variant" = tg ]; then tg_steiner=$steiner; fi
    rows+=("$(row "$tool" "$points" "$tets" "$steiner" "$total" "$wall" "$rss" "${kinds:+steiner $kinds}")")
  done
  stages+=("$(awk -v c="$m" -v v="$(fm_stage validate)" -v d="$(fm_stage delaunay)" -v e="$(fm_stage edges)" \
      -v f="$(fm_stage faces)" -v k="$(fm_stage classify)" \
      -v td="$(tg_seconds "$w.tn.log" Delaunay)" -v ts="$(tg_seconds "$w.tn.log" 'Surface mesh')" \
      -v tsg="$(tg_seconds "$w.tn.log" 'Segment recovery')" -v tf="$(tg_seconds "$w.tn.log" 'Facet recovery')" \
      -v tx="$(tg_seconds "$w.tn.log" 'Exterior tets removal')" -v to="$(tg_seconds "$w.tn.log" Optimization)" 'BEGIN {
      printf "%-18s fragmesh validate %.3f delaunay %.3f edges %.3f faces %.3f classify %.3f | tetgen delaunay %.3f surface %.3f segments %.3f facets %.3f exterior %.3f optimise %.3f\n",
        c, v, d, e, f, k, td, ts, tsg, tf, tx, to }')")
  ratios+=("$(awk -v c="$m" -v fm="$fm_cpu" -v fmw="$fm_total" -v tn="$tn_total" -v fw="$fm_wall" -v tw="$tn_wall" \
      -v fr="$fm_rss" -v tr="$tn_rss" -v fs="$fm_steiner" -v ts="${tg_steiner:-0}" -v fv="$(fm_stage validate)" 'BEGIN {
      sr = (ts > 0 ? sprintf("%.2f", fs / ts) : (fs == 0 ? "0/0" : "inf"));
      printf "%-18s mesh cpu %5.2f (~%5.2f without our validation; internal wall %5.2f)   process wall %5.2f   peak RSS %5.2f   Steiner %s (%d vs %d)\n", c,
        (tn > 0 ? fm / tn : 0), (tn > 0 && fmw > 0 ? fm * (1 - fv / fmw) / tn : 0), (tn > 0 ? fmw / tn : 0),
        (tw > 0 ? fw / tw : 0), (tr > 0 ? fr / tr : 0), sr, fs, ts }')")

  # Checks: tetgen's regions and volumes (its .ele from the -pMAV run), ours against the JSON.
  if [ $tg_rc -eq 0 ] && [ -f "$w.1.ele" ]; then
    if tgc=$(check_tetgen_mesh "$w.1" "$json" 2>&1); then tgs=ok; else tgs=FAIL; failures=$((failures + 1)); fi
  else
    tgc="tetgen failed or wrote no $w.1.ele"; tgs=FAIL; failures=$((failures + 1))
  fi
  if fmc=$(check_our_volumes "$w.fm.log" "$json" 2>&1); then fms=ok; else fms=FAIL; failures=$((failures + 1)); fi
  checks+=("$(printf '%-18s tetgen %s: %s | fragmesh %s: %s' "$m" "$tgs" "$tgc" "$fms" "$fmc")")
  [ $keep = 1 ] || rm -f "$w".1.node "$w".1.ele "$w".1.face "$w".1.edge
done
echo "load average after:  $(cut -d' ' -f1-3 /proc/loadavg)"

echo
echo "mesh s: CPU seconds of the meshing call (fm_mesh_build; tetgen's -V total minus output, also CPU);"
echo "wall s: the whole process (/usr/bin/time -v); all medians of $repeat runs, RSS the largest."
printf '%-18s %-22s %8s %8s %7s %9s %9s %9s  %s\n' model tool points tets Steiner "mesh s" "wall s" "RSS MiB" notes
for r in "${rows[@]}"; do echo "$r"; done
echo
echo "stages (median seconds; fragmesh's are wall clock, tetgen's CPU, from -pMAVNEF):"
for r in "${stages[@]}"; do echo "$r"; done
echo
echo "ratios fragmesh / tetgen -pMAVNEF (below 1: fragmesh faster / smaller / fewer):"
for r in "${ratios[@]}"; do echo "$r"; done
echo
echo "checks (tetgen's .ele region attributes and volumes vs the JSON; our region volumes vs the JSON):"
for r in "${checks[@]}"; do echo "$r"; done
for r in "${failed[@]}"; do echo "$r"; done
[ $failures -eq 0 ]

#!/bin/bash
# The distributed run's figures: one model meshed by pvbatch on 1 rank (the whole mesh) and
# under mpirun on K ranks (each rank its part, Filter/fragmesh_pvbatch.py), same options, in
# the same run: wall seconds of the whole pvbatch process, their ratio, total tets and bad
# tets over the pieces (shared/tools' counts come from the written pieces), and whether the
# parts were meshed alone (MeshedInParts) or cut from the whole mesh.
#   Testing/Benchmarks/bench_mpi.sh --plugin PATH/FragmeshPlugin.so [--model M.vtp]
#                                   [--ranks "2"] [--threads N] [-- --Property value ...]
# Needs pvbatch and mpirun (ParaView flavour). Not part of the test run.
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
plugin=
model=$src/../shared/data/layers_fault.vtp
ranks="2"
threads=1
while [ $# -gt 0 ]; do
  case "$1" in
    --plugin) plugin=$2; shift 2 ;;
    --model) model=$2; shift 2 ;;
    --ranks) ranks=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --) shift; break ;;
    *) echo "bench_mpi: unknown option $1" >&2; exit 2 ;;
  esac
done
[ -n "$plugin" ] || { echo "bench_mpi: --plugin PATH is required" >&2; exit 2; }
[ -f "$model" ] || { echo "bench_mpi: $model is absent, nothing to do"; exit 0; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
work=$(mktemp -d "${TMPDIR:-/tmp}/fragmesh-mpi.XXXXXX")
trap 'rm -rf "$work"' EXIT
script=$src/Filter/fragmesh_pvbatch.py
summary() { # the pieces of $1.pvtu: tets, bad tets (statistics' BadTetsAfter summed), parts flag
  /usr/bin/python3 - "$1" <<'PY'
import sys
from vtkmodules.vtkIOXML import vtkXMLPUnstructuredGridReader
r = vtkXMLPUnstructuredGridReader()
r.SetFileName(sys.argv[1])
r.UpdateInformation()
n = r.GetNumberOfPieces()
tets = bad = 0
parts = []
for p in range(n):
    r.UpdatePiece(p, n, 0)
    d = r.GetOutput()
    tets += d.GetNumberOfCells()
    f = d.GetFieldData()
    a = f.GetArray("BadTetsAfter")
    if a is not None and f.GetArray("MeshedInParts") is not None and f.GetArray("MeshedInParts").GetTuple1(0) == 1:
        bad += int(a.GetTuple1(0))   # a part's own statistics
    elif a is not None and p == 0:
        bad = int(a.GetTuple1(0))    # the whole mesh's statistics, once
    m = f.GetArray("MeshedInParts")
    parts.append(int(m.GetTuple1(0)) if m is not None else -1)
print("%d %d %s" % (tets, bad, ",".join(map(str, parts))))
PY
}
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)  model: $model  threads per rank: $threads  $*"
printf "%-8s %10s %10s %8s %8s %s\n" ranks wall_s ratio tets bad meshed_in_parts
t0=$(date +%s.%N)
pvbatch "$script" --plugin "$plugin" "$model" "$work/one.pvtu" --Threads "$threads" "$@" > "$work/one.log" 2>&1
t1=$(date +%s.%N)
one=$(echo "$t1 - $t0" | bc -l)
read -r tets bad parts < <(summary "$work/one.pvtu")
printf "%-8s %10.2f %10s %8d %8d %s\n" 1 "$one" 1.00 "$tets" "$bad" "$parts"
for k in $ranks; do
  t0=$(date +%s.%N)
  mpirun --oversubscribe -np "$k" pvbatch --symmetric "$script" --plugin "$plugin" "$model" \
    "$work/k$k.pvtu" --Threads "$threads" "$@" > "$work/k$k.log" 2>&1
  t1=$(date +%s.%N)
  w=$(echo "$t1 - $t0" | bc -l)
  read -r tets bad parts < <(summary "$work/k$k.pvtu")
  printf "%-8s %10.2f %10.2f %8d %8d %s\n" "$k" "$w" "$(echo "$w / $one" | bc -l)" "$tets" "$bad" "$parts"
  grep -h "cannot be meshed alone" "$work/k$k.log" | sed 's/^/  /' | head -3 || true
done

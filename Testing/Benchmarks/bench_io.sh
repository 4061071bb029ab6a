#!/usr/bin/env bash
# bench_io.sh -- the share of reading and writing in the whole fragmesh process, per output
# compressor, against the size of the files written.
#
#   bench_io.sh [--fragmesh BIN] [--data DIR] [--compress "lz4 zlib none"] [MODEL ...]
#
# Per model (default: every non-bad model of ../shared/data) and compressor: one run of
# `fragmesh MODEL.vtp --compress C --stats-json` under /usr/bin/time. Prints the process wall
# time, the core's SecondsTotal, the CLI's SecondsRead (reading the input, seeds included) and
# SecondsWrite (writing .vtu and .boundary.vtp), the I/O share (read + write) / wall, and the
# bytes written. Options as fragmesh's defaults otherwise. Not a test: figures only.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
fragmesh=$repo/build/bin/fragmesh
data=$repo/../shared/data
compressors="lz4 zlib none"
models=()
while [ $# -gt 0 ]; do
  case $1 in
    --fragmesh) fragmesh=$2; shift ;;
    --data) data=$2; shift ;;
    --compress) compressors=$2; shift ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) models+=("$1") ;;
  esac
  shift
done
if [ ${#models[@]} -eq 0 ]; then
  for j in "$data"/*.json; do
    n=$(basename "$j" .json)
    case $n in bad_*) continue ;; esac
    [ -f "$data/$n.vtp" ] && models+=("$n")
  done
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '%-20s %-5s %8s %8s %8s %8s %7s %12s\n' model comp wall core read write io% bytes
for m in "${models[@]}"; do
  for c in $compressors; do
    /usr/bin/time -f '%e' -o "$work/time" "$fragmesh" "$data/$m.vtp" -o "$work/$m.vtu" -q \
      --compress "$c" --stats-json "$work/$m.json" > /dev/null 2>&1 || { echo "$m $c: failed"; continue; }
    wall=$(cat "$work/time")
    bytes=$(( $(stat -c %s "$work/$m.vtu") + $(stat -c %s "$work/$m.boundary.vtp") ))
    /usr/bin/python3 - "$work/$m.json" "$m" "$c" "$wall" "$bytes" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["statistics"]
wall = float(sys.argv[4])
io = s["SecondsRead"] + s["SecondsWrite"]
print("%-20s %-5s %8.3f %8.3f %8.3f %8.3f %6.1f%% %12s" % (sys.argv[2], sys.argv[3], wall,
      s["SecondsTotal"], s["SecondsRead"], s["SecondsWrite"], 100 * io / wall, sys.argv[5]))
PY
  done
done

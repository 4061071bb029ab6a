#!/bin/bash
# Builds the libFuzzer harnesses (build_fuzz.sh) and runs each for SECONDS (default 60), one
# after another, then prints per harness: executions, coverage (libFuzzer's cov: edges and
# ft: features), corpus size, and findings (crash/leak/timeout/oom inputs written).
# Usage: run_fuzz.sh [SECONDS] [HARNESS ...]     (default: all four)
#   harnesses: c_api off_reader tetgen_reader gmsh_reader
# Build folder: $FRAGMESH_FUZZ_BUILD (default build-tests/fuzz beside the sources). The
# corpus grows in BUILD/corpus/NAME (seeded from make_seed_corpus.py on the first run), the
# findings land in BUILD/findings/NAME, the logs in BUILD/logs/NAME.log. A finding stops its
# harness (libFuzzer's default); reproduce with BUILD/fuzz_NAME FILE.
# C API inputs that validate but fail with FM_ERR_RECOVERY_FAILED / FM_ERR_INTERNAL (bugs by
# fragmesh.h's words, but not crashes) are saved to BUILD/suspects/c_api and counted apart;
# set FRAGMESH_FUZZ_STRICT=1 to make them findings.
# FRAGMESH_FUZZ_KEEP_GOING=1 runs libFuzzer in fork mode (-fork=1 -ignore_crashes=1
# -ignore_timeouts=1 -ignore_ooms=1): a finding no longer stops the harness, and the summary
# lists the distinct crash sites (first frame in fragmesh code) with their counts, so that a
# known, unfixed bug does not hide new ones.
# Exit status: 1 when any harness had a finding, else 0.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
out=${FRAGMESH_FUZZ_BUILD:-$src/build-tests/fuzz}
secs=${1:-60}
shift || true
names=("$@")
[ ${#names[@]} -gt 0 ] || names=(c_api off_reader tetgen_reader gmsh_reader)

bash "$here/build_fuzz.sh" "$out"
seeds="$out/seeds"
if [ ! -d "$seeds" ]; then
  py=/usr/bin/python3
  [ -x "$py" ] || py=python3
  "$py" "$here/make_seed_corpus.py" "$seeds"
fi

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
mkdir -p "$out/logs" "$out/suspects/c_api" "$out/tmp"
# the reader harnesses write their input files under $TMPDIR/fragmesh-fuzz-PID
export TMPDIR="$out/tmp"
export FRAGMESH_FUZZ_SAVE="$out/suspects/c_api"
declare -A seedset=([c_api]=c_api [off_reader]=off [tetgen_reader]=tetgen [gmsh_reader]=gmsh)
declare -A maxlen=([c_api]=600 [off_reader]=65536 [tetgen_reader]=65536 [gmsh_reader]=65536)
rows=()
bad=0
for n in "${names[@]}"; do
  [ -n "${seedset[$n]:-}" ] || { echo "run_fuzz: unknown harness $n" >&2; exit 2; }
  corpus="$out/corpus/$n"
  finds="$out/findings/$n"
  mkdir -p "$corpus" "$finds"
  [ -n "$(ls -A "$corpus")" ] || cp "$seeds/${seedset[$n]}/"* "$corpus/" 2>/dev/null || true
  before=$(ls "$finds" | grep -vc '^slow-unit-' || true)
  sbefore=$(ls "$out/suspects/c_api" | wc -l)
  log="$out/logs/$n.log"
  stamp="$out/logs/$n.start"
  touch "$stamp"
  echo "=== run_fuzz: $n for ${secs}s (log $log) ==="
  mode=()
  [ "${FRAGMESH_FUZZ_KEEP_GOING:-0}" = 1 ] && mode=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
  set +e
  "$out/fuzz_$n" "$corpus" ${mode[@]+"${mode[@]}"} -max_total_time="$secs" -timeout=30 \
    -rss_limit_mb=2048 -max_len="${maxlen[$n]}" -print_final_stats=1 \
    -artifact_prefix="$finds/" > "$log" 2>&1
  rc=$?
  set -e
  # fork mode prints no final stats: its progress lines carry the executions
  if [ ${#mode[@]} -gt 0 ]; then runs=$(grep -o '^#[0-9]*' "$log" | tail -1 | tr -d '#'); else
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  fi
  if [ -z "$runs" ]; then runs=$(grep -o '^#[0-9]*' "$log" | tail -1 | tr -d '#'); fi
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -1)
  corp=$(ls "$corpus" | wc -l)
  # slow-unit-* files (an input over libFuzzer's 10 s report threshold, below -timeout) are
  # listed apart: not findings
  found=$(( $(ls "$finds" | grep -vc '^slow-unit-' || true) - before ))
  slow=$(find "$finds" -type f -newer "$stamp" -name 'slow-unit-*' | wc -l)
  susp=$(( $(ls "$out/suspects/c_api" | wc -l) - sbefore ))
  [ "$rc" -eq 0 ] || [ "$found" -gt 0 ] || found=1   # died without an artifact: still a finding
  [ "$found" -eq 0 ] || bad=1
  detail=""
  [ "$found" -eq 0 ] || detail=" ($(grep -m1 -E 'ERROR: (AddressSanitizer|libFuzzer|LeakSanitizer)|runtime error|fuzz invariant' "$log" | cut -c1-120 || true))"
  [ "$slow" -eq 0 ] || detail+="  slow units $slow (max $(grep -o 'slowest_unit_time_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?') s)"
  row=$(printf '%-14s runs %-9s %-22s corpus %-6s findings %s%s' "$n" "${runs:-?}" "${cov:-cov: ?}" "$corp" "$found" "$detail")
  if [ "$n" = c_api ]; then row+="  suspects $susp"; fi
  rows+=("$row")
  if [ "$found" -gt 0 ]; then
    # each new finding replayed alone: its kind and first stack frame in fragmesh code
    for f in $(find "$finds" -type f -newer "$stamp" ! -name 'slow-unit-*'); do
      timeout 120 "$out/fuzz_$n" "$f" 2>&1 |
        awk '/ERROR: [A-Za-z]+Sanitizer|runtime error|fuzz invariant|ERROR: libFuzzer/ && !kind {
               kind = $0; sub(/^==[0-9]+==/, "", kind); sub(/ on address.*/, "", kind) }
             kind && /\/(Mesher|Filter)\// && !site { site = $0; sub(/^ +#[0-9]+ 0x[0-9a-f]+ in /, "", site) }
             END { print (kind ? kind : "no report (timeout?)") " at " (site ? site : "?") }'
    done | sort | uniq -c | sort -rn | sed "s/^/    $n: /" > "$out/logs/$n.sites" || true
    rows+=("$(cat "$out/logs/$n.sites")")
  fi
done
echo "=== run_fuzz: ${secs}s per harness ==="
printf '%s\n' "${rows[@]}"
exit $bad

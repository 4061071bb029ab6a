#!/usr/bin/env bash
# driver_check.sh DRIVER -- black-box checks of fragmesh-delaunay on small .node files.
#
# Well-formed inputs (0- and 1-based, attributes, markers, comments, blank lines, CRLF,
# a duplicate point): exit 0, and the output is checked here, in awk, independently of
# the core: .node reproduces the input points, .ele indices are in range and distinct,
# every tet is positively oriented, no face is shared by more than two tets, the volumes
# add up to the convex hull's (the unit cube), every distinct point is used and the
# duplicate is not, and no input point lies inside a tet's circumsphere.
# Malformed inputs: exit 2 with "FILE:LINE:" naming the right line; core errors: exit 1
# and no output left behind. No case may crash (exit >= 128).
set -u
driver=${1:?usage: driver_check.sh PATH/TO/fragmesh-delaunay}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0
failed=0
ok() { passed=$((passed + 1)); echo "ok - $1"; }
bad() { failed=$((failed + 1)); echo "not ok - $1"; }

# 8 cube corners and 40 random interior points, as "x y z" lines (seeded: reproducible).
awk 'BEGIN { srand(7)
  for (i = 0; i < 8; i++) printf "%d %d %d\n", i % 2, int(i / 2) % 2, int(i / 4)
  for (i = 0; i < 40; i++) printf "%.17g %.17g %.17g\n", 0.05 + 0.9 * rand(), 0.05 + 0.9 * rand(), 0.05 + 0.9 * rand() }' \
  >"$tmp/xyz"
n=$(wc -l <"$tmp/xyz")

# 0-based, 2 attributes and a marker, comments, blank lines, tabs, CRLF on some lines.
awk -v n="$n" 'BEGIN { print "# a comment before the header"; print ""; printf "%d  3\t2 1  # header\n", n }
  { printf "%d\t%s %s %s  %.3f -1e-3 %d", NR - 1, $1, $2, $3, NR * 0.5, NR % 3
    if (NR % 5 == 0) printf "  # point comment"
    printf (NR % 4 == 0) ? "\r\n" : "\n"
    if (NR % 7 == 0) print "" }
  END { print "# trailing comment" }' "$tmp/xyz" >"$tmp/zero.node"
# 1-based, header with defaults (dimension only), no attributes.
awk -v n="$n" 'BEGIN { printf "%d 3\n", n } { printf "%d %s %s %s\n", NR, $1, $2, $3 }' "$tmp/xyz" >"$tmp/one.node"
# 1-based with point n+1 repeating point 10.
awk -v n="$n" 'BEGIN { printf "%d 3 0 0\n", n + 1 } { printf "%d %s %s %s\n", NR, $1, $2, $3; if (NR == 10) d = $0 }
  END { printf "%d %s\n", n + 1, d }' "$tmp/xyz" >"$tmp/dup.node"

# check_output NAME IN PREFIX BASE NPOINTS DUPLICATE(-1 if none)
check_output() {
  local name=$1 in=$2 prefix=$3 base=$4 np=$5 dup=$6
  awk -v base="$base" -v np="$np" -v dup="$dup" -v name="$name" '
    function fail(msg) { print "  " name ": " msg; errors++ }
    FNR == 1 { file++ }
    file == 1 { sub(/#.*/, ""); if (NF == 0) next; if (!hdr1) { hdr1 = 1; next }
                inx[$1 - base] = $2; iny[$1 - base] = $3; inz[$1 - base] = $4; next }
    file == 2 { if (FNR == 1) { if ($1 != np || $2 != 3) fail("bad .node header " $0); next }
                i = FNR - 2
                if ($1 != i + base) fail(".node line " FNR " has index " $1)
                if ($2 != inx[i] || $3 != iny[i] || $4 != inz[i]) fail(".node point " $1 " differs from the input")
                x[i] = $2; y[i] = $3; z[i] = $4; nn++; next }
    file == 3 { if (FNR == 1) { m = $1; if ($2 != 4) fail("bad .ele header " $0); next }
                t = FNR - 2
                if (NF != 5) fail(".ele line " FNR " has " NF " fields")
                if ($1 != t + base) fail(".ele line " FNR " has index " $1)
                for (k = 0; k < 4; k++) {
                  v[k] = $(k + 2) - base
                  if (v[k] < 0 || v[k] >= np || v[k] != int(v[k])) { fail("tet " $1 " vertex " $(k + 2) " out of range"); next }
                  used[v[k]] = 1
                }
                for (a = 0; a < 4; a++) for (b = a + 1; b < 4; b++) if (v[a] == v[b]) fail("tet " $1 " repeats a vertex")
                T0[t] = v[0]; T1[t] = v[1]; T2[t] = v[2]; T3[t] = v[3]; nt++ }
    function det(a, b, c, d,   ux, uy, uz, vx, vy, vz, wx, wy, wz) {
      ux = x[b] - x[a]; uy = y[b] - y[a]; uz = z[b] - z[a]
      vx = x[c] - x[a]; vy = y[c] - y[a]; vz = z[c] - z[a]
      wx = x[d] - x[a]; wy = y[d] - y[a]; wz = z[d] - z[a]
      return ux * (vy * wz - vz * wy) - uy * (vx * wz - vz * wx) + uz * (vx * wy - vy * wx) }
    function face(a, b, c,   s) { # sorted key
      if (a > b) { s = a; a = b; b = s } if (b > c) { s = b; b = c; c = s } if (a > b) { s = a; a = b; b = s }
      faces[a " " b " " c]++ }
    END {
      if (nn != np) fail(".node has " nn " points, expected " np)
      if (nt != m) fail(".ele header says " m " tets, file has " nt)
      if (nt == 0) fail("no tets")
      vol = 0
      for (t = 0; t < nt; t++) {
        d6 = det(T0[t], T1[t], T2[t], T3[t])
        if (d6 <= 0) fail("tet " t + base " is not positively oriented (det " d6 ")")
        vol += d6 / 6
        face(T1[t], T2[t], T3[t]); face(T0[t], T2[t], T3[t]); face(T0[t], T1[t], T3[t]); face(T0[t], T1[t], T2[t])
        # circumcentre c solves 2 (p_k - p_0) . c = |p_k|^2 - |p_0|^2, by Cramer
        a = T0[t]; split(T1[t] " " T2[t] " " T3[t], q, " ")
        for (k = 1; k <= 3; k++) {
          ax[k] = 2 * (x[q[k]] - x[a]); ay[k] = 2 * (y[q[k]] - y[a]); az[k] = 2 * (z[q[k]] - z[a])
          rh[k] = x[q[k]]^2 + y[q[k]]^2 + z[q[k]]^2 - x[a]^2 - y[a]^2 - z[a]^2 }
        D = ax[1] * (ay[2] * az[3] - az[2] * ay[3]) - ay[1] * (ax[2] * az[3] - az[2] * ax[3]) + az[1] * (ax[2] * ay[3] - ay[2] * ax[3])
        cx = (rh[1] * (ay[2] * az[3] - az[2] * ay[3]) - ay[1] * (rh[2] * az[3] - az[2] * rh[3]) + az[1] * (rh[2] * ay[3] - ay[2] * rh[3])) / D
        cy = (ax[1] * (rh[2] * az[3] - az[2] * rh[3]) - rh[1] * (ax[2] * az[3] - az[2] * ax[3]) + az[1] * (ax[2] * rh[3] - rh[2] * ax[3])) / D
        cz = (ax[1] * (ay[2] * rh[3] - rh[2] * ay[3]) - ay[1] * (ax[2] * rh[3] - rh[2] * ax[3]) + rh[1] * (ax[2] * ay[3] - ay[2] * ax[3])) / D
        r2 = (x[a] - cx)^2 + (y[a] - cy)^2 + (z[a] - cz)^2
        for (p = 0; p < np; p++)   # a tolerance: the 8 corners are exactly cospherical
          if ((x[p] - cx)^2 + (y[p] - cy)^2 + (z[p] - cz)^2 < r2 * (1 - 1e-9)) { fail("point " p + base " inside the circumsphere of tet " t + base); break }
      }
      for (f in faces) if (faces[f] > 2) fail("face " f " in " faces[f] " tets")
      if (vol < 1 - 1e-9 || vol > 1 + 1e-9) fail("volumes add up to " vol ", the hull is the unit cube")
      for (p = 0; p < np; p++) {
        if (p == dup - base && (p in used)) fail("duplicate point " p + base " is in a tet")
        if (p != dup - base && !(p in used)) fail("point " p + base " is in no tet")
      }
      exit errors > 0 }' "$in" "$prefix.node" "$prefix.ele"
}

run_good() { # NAME FILE BASE NPOINTS DUP EXPECTED_DUPLICATES
  local name=$1 f=$2 out=$tmp/out_$1
  "$driver" "$f" "$out" >"$tmp/$name.stdout" 2>"$tmp/$name.stderr"
  local rc=$?
  if [ $rc -ne 0 ]; then bad "$name: exit $rc: $(head -c 300 "$tmp/$name.stderr")"; return; fi
  if ! grep -q "^duplicates: $6\$" "$tmp/$name.stdout"; then bad "$name: expected 'duplicates: $6' in the report"; return; fi
  if ! grep -q "^tets: $(head -n 1 "$out.ele" | awk '{ print $1 }')\$" "$tmp/$name.stdout"; then
    bad "$name: the report's tet count differs from the .ele"; return; fi
  if check_output "$name" "$f" "$out" "$3" "$4" "$5"; then ok "$name"; else bad "$name: output check"; fi
}
run_good zero-based "$tmp/zero.node" 0 "$n" -1 0
run_good one-based "$tmp/one.node" 1 "$n" -1 0
run_good duplicate "$tmp/dup.node" 1 $((n + 1)) $((n + 1)) 1

# run_bad NAME EXPECTED_EXIT FILE [LINE [TEXT]]: the exit status, "FILE:LINE:" and TEXT in the
# message, and no output files left.
run_bad() {
  local name=$1 want=$2 f=$3 line=${4:-} text=${5:-} out=$tmp/bad_$1
  "$driver" "$f" "$out" >/dev/null 2>"$tmp/$name.stderr"
  local rc=$?
  local msg
  msg=$(head -c 400 "$tmp/$name.stderr")
  if [ $rc -ne "$want" ]; then bad "$name: exit $rc, expected $want ($msg)"; return; fi
  if [ -n "$line" ] && ! grep -qF "$f:$line:" "$tmp/$name.stderr"; then bad "$name: message lacks '$f:$line:' ($msg)"; return; fi
  if [ -n "$text" ] && ! grep -qiF "$text" "$tmp/$name.stderr"; then bad "$name: message lacks '$text' ($msg)"; return; fi
  if [ ! -s "$tmp/$name.stderr" ]; then bad "$name: no message"; return; fi
  if [ -e "$out.node" ] || [ -e "$out.ele" ]; then bad "$name: left output files behind"; return; fi
  ok "$name"
}
mk() { printf -- "$2" >"$tmp/$1.node"; echo "$tmp/$1.node"; }

head -n 21 "$tmp/one.node" >"$tmp/truncated.node"
run_bad truncated 2 "$tmp/truncated.node" 21 "ends after 20 of the $n points"
head -c 700 "$tmp/one.node" >"$tmp/cut.node"   # cut inside a line
run_bad cut-mid-line 2 "$tmp/cut.node"
printf '\x00\x01\x02garbage\xff\xfe\n\x7fELF\n' >"$tmp/garbage.node"
run_bad garbage 2 "$tmp/garbage.node" 1
head -c 4096 /dev/urandom >"$tmp/random.node"
run_bad random-bytes 2 "$tmp/random.node"
run_bad dimension 2 "$(mk dim '5 2 0 0\n1 0 0\n2 1 0\n3 0 1\n4 1 1\n5 2 2\n')" 1 dimension
run_bad bad-number 2 "$(mk num '4 3 0 0\n1 0 0 0\n2 1 0 0\n3 1.2.3 1 0\n4 0 0 1\n')" 4 "1.2.3"
run_bad nan 2 "$(mk nan '4 3 0 0\n1 0 0 0\n2 nan 0 0\n3 0 1 0\n4 0 0 1\n')" 3 nan
run_bad inf 2 "$(mk inf '4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 inf\n')" 5
run_bad overflow 2 "$(mk ovf '4 3 0 0\n1 0 0 0\n2 1e999 0 0\n3 0 1 0\n4 0 0 1\n')" 3 range
run_bad hex-float 2 "$(mk hex '4 3 0 0\n1 0 0 0\n2 0x1p3 0 0\n3 0 1 0\n4 0 0 1\n')" 3
run_bad index-gap 2 "$(mk gap '4 3 0 0\n1 0 0 0\n2 1 0 0\n4 0 1 0\n5 0 0 1\n')" 4 "expected"
run_bad first-index 2 "$(mk first '4 3 0 0\n7 0 0 0\n8 1 0 0\n9 0 1 0\n10 0 0 1\n')" 2
run_bad missing-attribute 2 "$(mk attr '4 3 1 0\n1 0 0 0 5\n2 1 0 0\n3 0 1 0 5\n4 0 0 1 5\n')" 3 fields
run_bad extra-field 2 "$(mk extra '4 3 0 0\n1 0 0 0\n2 1 0 0 9\n3 0 1 0\n4 0 0 1\n')" 3 fields
run_bad bad-marker 2 "$(mk marker '4 3 0 1\n1 0 0 0 1\n2 1 0 0 x\n3 0 1 0 1\n4 0 0 1 1\n')" 3 marker
run_bad marker-flag 2 "$(mk flag '4 3 0 7\n1 0 0 0\n')" 1 marker
run_bad huge-count 2 "$(mk huge '999999999999 3 0 0\n1 0 0 0\n')" 1
run_bad negative-count 2 "$(mk neg '-4 3 0 0\n')" 1
run_bad extra-lines 2 "$(mk more '4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n5 1 1 1\n')" 6
run_bad empty 2 "$(mk empty '')" 1
run_bad only-comments 2 "$(mk comments '# nothing\n\n   # here\n')"
run_bad header-garbage 2 "$(mk hdr 'points: four\n')" 1
# Core errors: exit 1 with the core's message, no output left.
run_bad coplanar 1 "$(mk coplanar '5 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 1 1 0\n5 0.5 0.25 0\n')"
run_bad three-points 1 "$(mk three '3 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n')"
run_bad all-duplicates 1 "$(mk alldup '5 3 0 0\n1 1 2 3\n2 1 2 3\n3 1 2 3\n4 1 2 3\n5 1 2 3\n')"
run_bad missing-file 1 "$tmp/does-not-exist.node"

# Usage and output errors.
"$driver" >/dev/null 2>&1; rc=$?
[ $rc -eq 2 ] && ok "no arguments: exit 2" || bad "no arguments: exit $rc"
"$driver" "$tmp/one.node" "$tmp/no/such/dir/out" >/dev/null 2>"$tmp/unwritable.stderr"; rc=$?
[ $rc -eq 1 ] && grep -q "no/such/dir" "$tmp/unwritable.stderr" && ok "unwritable output: exit 1" \
  || bad "unwritable output: exit $rc ($(head -c 200 "$tmp/unwritable.stderr"))"

echo "$passed passed, $failed failed"
[ $failed -eq 0 ]

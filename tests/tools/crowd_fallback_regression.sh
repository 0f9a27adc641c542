#!/usr/bin/env bash
# Regression (issue 24, 25 Dec): the 96-agent doorway with the SPGP that gives way, seed
# 3, overlapped (a4 and a6, -0.13 mm at 523.85 s; the full run to -1.0 mm) after a
# component that neither the fast path nor Ipopt solved braked, and braking keeps no
# barrier row. The filter now takes the least-violating of the fast path's iterate,
# Ipopt's last iterate and braking. The run is cut at 530 s (the same trajectory up to
# there; about 35 s of CPU) and must show no overlap, no braking, and the fallback taken.
set -euo pipefail
scenario_tool=$1 sim=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$scenario_tool" generate --kind doorway --agents 96 -o "$work/full.yaml" > /dev/null
sed 's/^\(  *\)time_limit: .*/\1time_limit: 530/' "$work/full.yaml" > "$work/d96.yaml"
grep -q 'time_limit: 530' "$work/d96.yaml" || { echo "crowd_fallback_regression: no time_limit to cut"; exit 1; }
# Exit 3: the run ends with agents short of their goals (cut at 530 s); the verdict below.
rc=0
"$sim" run "$work/d96.yaml" --controller spgp_yield --seed 3 --out-dir "$work/out" > "$work/out.txt" || rc=$?
[ "$rc" = 0 ] || [ "$rc" = 3 ] || { echo "crowd_fallback_regression: fleet_sim exited $rc"; cat "$work/out.txt"; exit 1; }
json=$(ls "$work"/out/*_s3.json)
field() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$json" "$1"; }
fail() { echo "crowd_fallback_regression: $*"; cat "$work/out.txt"; exit 1; }
[ "$(field collisions)" = 0 ] || fail "$(field collisions) collisions, min separation $(field min_separation) m"
[ "$(field fallbacks)" = 0 ] || fail "$(field fallbacks) braking agent-ticks"
[ "$(field least_violation_fallbacks)" -ge 1 ] || fail "the least-violation fallback was not exercised"
echo "crowd_fallback_regression: 0 collisions, 0 braking, $(field least_violation_fallbacks) least-violating fallbacks"

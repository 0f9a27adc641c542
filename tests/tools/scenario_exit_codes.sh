#!/usr/bin/env bash
# Exit codes of the tools on hostile scenario files (docs/scenario-format.md):
# 0 ok, 1 refused, 2 bad command line, 3 run failed; never a crash (134, 139).
set -uo pipefail
scenario=$1 sim=$2 scenarios=$3 launch=${4:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failed=0
expect() {  # expect RC DESCRIPTION COMMAND...
  local want=$1 what=$2; shift 2
  "$@" > "$work/out.txt" 2> "$work/err.txt"
  local rc=$?
  if [ "$rc" != "$want" ]; then
    echo "scenario_exit_codes: $what: exit $rc, expected $want"; tail -5 "$work/err.txt"; failed=1
  fi
}
printf 'name: huge\nworld:\n  bounds: {min: [-1e308, -1e308], max: [1e308, 1e308]}\nagents:\n  - {id: a, start: [-9e307, 0], goal: [9e307, 0]}\n' > "$work/huge.yaml"
sed 's/time_limit: [0-9.]*/time_limit: 2/' "$scenarios/doorway.yaml" > "$work/short.yaml"
grep -q 'time_limit: 2,' "$work/short.yaml" || { echo "scenario_exit_codes: cannot shorten doorway.yaml"; exit 1; }
head -c $((33 * 1024 * 1024)) /dev/zero > "$work/big.yaml"

expect 0 "check of the shipped doorway" "$scenario" check "$scenarios/doorway.yaml"
expect 1 "check of huge bounds" "$scenario" check "$work/huge.yaml"
grep -q 'huge.yaml:3:18: world.bounds.min\[0\]: out of range' "$work/err.txt" || { echo "no position/field for huge bounds"; failed=1; }
expect 1 "check of a file over the size cap" "$scenario" check "$work/big.yaml"
grep -q 'file too large' "$work/err.txt" || { echo "no size message"; failed=1; }
expect 2 "check without files" "$scenario" check
expect 2 "generate over the agent cap" "$scenario" generate --agents 100001 -o "$work/x.yaml"
expect 1 "generate of a world over the limits" "$scenario" generate --agents 100000 --area-per-agent 20 -o "$work/x.yaml"
expect 1 "run of huge bounds" "$sim" run "$work/huge.yaml"
expect 0 "run of the doorway" "$sim" run "$scenarios/doorway.yaml" --controller spgp
expect 3 "run out of time" "$sim" run "$work/short.yaml" --controller spgp
expect 2 "run with an unknown option" "$sim" run "$scenarios/doorway.yaml" --bogus
if [ -n "$launch" ]; then
  expect 1 "launch of huge bounds" "$launch" "$work/huge.yaml" --domain 0
  expect 2 "launch with an unknown option" "$launch" "$work/huge.yaml" --bogus
fi
exit $failed

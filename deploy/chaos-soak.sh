#!/usr/bin/env bash
# Long runs of the fault simulator: rounds of `fleet_chaos sweep` over the small worlds
# (doorway, hallway, L-corner of 4, the T-junction of 6) at every fault level within
# the envelope, each round on fresh fault seeds, until M minutes have passed; then the
# totals per level. Deterministic: a round's seeds are printed, and a failing seed
# replays with `fleet_chaos run WORLD --faults LEVEL --seed S --time-factor 3`.
#
#   deploy/chaos-soak.sh [--minutes M] [--seeds-per-round N] [--jobs J] [--bin DIR]
#
# Exit 0 when no run overlapped, 1 when one did (its replay command is printed), 2 on a
# bad command line. Runs on this machine only: no network.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
minutes=10 seeds=20 jobs="$(nproc)" bin="$root/build/bin"
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) minutes="$2"; shift 2 ;;
    --seeds-per-round) seeds="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "chaos-soak: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$minutes" =~ ^[0-9]+([.][0-9]+)?$ ]] || { echo "chaos-soak: --minutes must be a number, not '$minutes'" >&2; exit 2; }
[[ "$seeds" =~ ^[1-9][0-9]*$ ]] || { echo "chaos-soak: --seeds-per-round must be a positive integer" >&2; exit 2; }
[ -x "$bin/fleet_chaos" ] || { echo "chaos-soak: no $bin/fleet_chaos (run deploy/build.sh)" >&2; exit 2; }

levels=none,loss10,loss30,loss50,bursts,delay,daemon_load,agent_load,envelope
worlds=(doorway:4 hallway:4 l_corner:4 "$root/service/scenarios/tjunction_6.yaml")
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
end=$(python3 -c "import time; print(time.time() + 60 * $minutes)")
first=1 round=0
while python3 -c "import sys, time; sys.exit(0 if time.time() < $end else 1)"; do
  round=$((round + 1))
  "$bin/fleet_chaos" sweep "${worlds[@]}" --levels "$levels" --seeds "$seeds" --first-seed "$first" \
    --jobs "$jobs" --time-factor 3 --json "$work/round_$round.json" > "$work/round_$round.txt"
  echo "chaos-soak: round $round, seeds $first-$((first + seeds - 1)): $(tail -1 "$work/round_$round.txt")"
  first=$((first + seeds))
done

exec python3 - "$work" "$minutes" <<'PY'
import glob, json, sys
cells, failing = {}, []
for path in sorted(glob.glob(sys.argv[1] + "/round_*.json")):
    for c in json.load(open(path)):
        t = cells.setdefault(c["level"], {"runs": 0, "overlaps": 0, "all_arrived": 0, "agent_seconds": 0.0})
        for k in ("runs", "overlaps", "all_arrived", "agent_seconds"):
            t[k] += c[k]
        failing += [f'fleet_chaos run {c["spec"]} --faults {c["level"]} --seed {f["seed"]} --time-factor 3 ({f["what"]}, {f["gap"]:.4f} m)' for f in c["failing"]]
print(f"\nchaos-soak: {sys.argv[2]} minutes")
print(f'{"level":<12} {"runs":>7} {"overlaps":>9} {"all arrived":>12} {"agent-seconds":>14}')
total = {"runs": 0, "overlaps": 0, "agent_seconds": 0.0}
for level, t in cells.items():
    print(f'{level:<12} {t["runs"]:>7} {t["overlaps"]:>9} {100.0 * t["all_arrived"] / max(t["runs"], 1):>11.1f}% {t["agent_seconds"]:>14.0f}')
    for k in total:
        total[k] += t[k]
print(f'{"all":<12} {total["runs"]:>7} {total["overlaps"]:>9} {"":>12} {total["agent_seconds"]:>14.0f}')
for f in failing:
    print("  overlap, replay: " + f)
sys.exit(1 if total["overlaps"] else 0)
PY

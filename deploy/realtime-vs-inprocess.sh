#!/usr/bin/env bash
# Real time against in process (issue 24, item 3): each scenario's makespan in the
# in-process simulator (fleet_sim run, seed 1), in the real-time protocol in virtual
# time (fleet_chaos run --faults none, seed 1: the daemon's and the agents' own code,
# no machine), and over DDS in real time (fleet_launch --realtime, RUNS runs), with
# the ratio of the real-time median to the in-process makespan. Prints a Markdown
# table. Loopback only (deploy/fastdds/local_host.xml); nothing else should run.
#
#   deploy/realtime-vs-inprocess.sh [--runs N] [--domain D] [--out DIR]
#
# The scenarios: the four 2-agent mini-games and the 20-agent doorway (fleet_scenario
# generate --kind doorway --agents 20). Builds nothing: run deploy/build.sh first.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="$root/build/bin"
runs=3
domain=190
out="${TMPDIR:-/tmp}/realtime-vs-inprocess"
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    *) echo "realtime-vs-inprocess.sh: unknown option $1 (--runs N, --domain D, --out DIR)" >&2; exit 2 ;;
  esac
done
export FASTRTPS_DEFAULT_PROFILES_FILE="${FASTRTPS_DEFAULT_PROFILES_FILE:-$root/deploy/fastdds/local_host.xml}"
mkdir -p "$out"
"$bin/fleet_scenario" generate --kind doorway --agents 20 -o "$out/doorway_20.yaml" >/dev/null
scenarios=()
for g in doorway intersection hallway l_corner; do scenarios+=("$root/service/scenarios/$g.yaml"); done
scenarios+=("$out/doorway_20.yaml")

field() {  # field FILE EXPR: a value of a JSON file (python3: Debian's, always there)
  python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print($2)" "$1"
}

echo "| scenario | in process | protocol in virtual time | over DDS, real time ($runs runs) | median / in process | collisions over DDS | on-time (lowest) |"
echo "|---|---|---|---|---|---|---|"
for file in "${scenarios[@]}"; do
  name="$(basename "$file" .yaml)"
  "$bin/fleet_sim" run "$file" --controller spgp --seed 1 --out-dir "$out/$name.sim" >/dev/null
  sim="$(field "$(ls "$out/$name.sim"/*_spgp_s1.json)" "d['makespan'] if d['success'] else -1")"
  chaos="$("$bin/fleet_chaos" run "$file" --faults none --seed 1 | sed -n 's/.*(makespan \([0-9.]*\) s).*/\1/p')"
  spans=()
  collisions=0
  on_time=1
  for k in $(seq 1 "$runs"); do
    json="$out/$name.rt$k.json"
    "$bin/fleet_launch" "$file" --realtime --domain "$domain" --json "$json" --out-dir "$out/$name.rt$k" \
      >"$out/$name.rt$k.log" 2>&1 || true
    spans+=("$(field "$json" "round(d['metrics']['makespan'], 2) if d['metrics']['success'] else -1")")
    collisions=$((collisions + $(field "$json" "d['metrics']['collisions']")))
    on_time="$(python3 -c "import sys; print(min(float(sys.argv[1]), float(sys.argv[2])))" "$on_time" \
      "$(field "$json" "d['on_time_ratio']")")"
  done
  summary="$(python3 - "$sim" "${spans[@]}" <<'PYEOF'
import statistics, sys
sim = float(sys.argv[1])
spans = [float(x) for x in sys.argv[2:]]
ok = [x for x in spans if x >= 0]
median = statistics.median(ok) if len(ok) == len(spans) else float("nan")
ratio = median / sim if sim > 0 and median == median else float("nan")
print(", ".join("%.2f" % x if x >= 0 else "failed" for x in spans) + " s (median %.2f)|%.3f" % (median, ratio))
PYEOF
)"
  printf '| %s | %.2f s | %s s | %s | %s | %s | %.4f |\n' "$name" "$sim" "${chaos:-?}" "${summary%%|*}" \
    "${summary##*|}" "$collisions" "$on_time"
done

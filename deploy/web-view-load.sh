#!/usr/bin/env bash
# What page clients cost the daemon in real time: runs a scenario over DDS twice with
# the web view on (fleet_launch --realtime --http), once with no page open and once
# with CLIENTS event streams open the whole run (python3, on 127.0.0.1), and prints
# the daemon's tick budget and state-to-command latency of both (docs/performance.md).
#   deploy/web-view-load.sh [--clients N] [--scenario FILE] [--port P] [--domain D]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
clients=100
scenario="$root/service/scenarios/hallway_10.yaml"
port=18190
domain=90
while [ $# -gt 0 ]; do
  case "$1" in
    --clients) clients="$2"; shift 2 ;;
    --scenario) scenario="$2"; shift 2 ;;
    --port) port="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    *) echo "web-view-load: unknown option $1" >&2; exit 2 ;;
  esac
done
export FASTRTPS_DEFAULT_PROFILES_FILE="${FASTRTPS_DEFAULT_PROFILES_FILE:-$root/deploy/fastdds/local_host.xml}"
out="$(mktemp -d /tmp/fleet_web_load.XXXXXX)"
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$out"' EXIT

# N event streams (reopened while the daemon is not up yet) until SIGTERM; counts the snapshots read.
streams() {
  exec python3 - "$1" "$2" "$3" <<'PY'
import signal, sys, threading, time, urllib.request
def over(*_):
    raise KeyboardInterrupt
signal.signal(signal.SIGTERM, over)
port, n, seconds = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3])
counts = [0] * n
end = time.time() + seconds
def stream(i):
    while time.time() < end:
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/events", timeout=5) as r:
                for line in r:
                    if line.startswith(b"event: snapshot"):
                        counts[i] += 1
                    if time.time() >= end:
                        return
        except Exception:
            time.sleep(0.2)
threads = [threading.Thread(target=stream, args=(i,), daemon=True) for i in range(n)]
for t in threads: t.start()
try:
    while any(t.is_alive() for t in threads):
        time.sleep(0.2)
except KeyboardInterrupt:  # the run is over
    pass
print(f"  {n} page clients read {sum(counts)} snapshots ({min(counts)}-{max(counts)} each)")
PY
}

run() {  # LABEL CLIENTS
  echo "$1:"
  local pid=""
  if [ "$2" -gt 0 ]; then
    streams "$port" "$2" 3600 &
    pid=$!
  fi
  "$root/build/bin/fleet_launch" "$scenario" --realtime --domain "$domain" --http "127.0.0.1:$port" \
    --out-dir "$out/$1" --json "$out/$1.json" >"$out/$1.log" 2>&1 || true
  if [ -n "$pid" ]; then
    kill -TERM "$pid"
    wait "$pid" || true
  fi
  python3 - "$out/$1.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
m = j["metrics"]
print(f"  arrived {m['arrived']}/{m['agents']}, collisions {m['collisions']}; ticks {j['ticks']}, "
      f"on-time ratio {j['on_time_ratio']:.4f}, compute median {j['median_compute_ms']:.2f} ms "
      f"(max {j['max_compute_ms']:.1f}), state-to-command median {j['latency_median_ms']:.2f} ms, "
      f"p99 {j['latency_p99_ms']:.2f} ms")
PY
  local warnings
  warnings=$(grep -c " warning " "$out/$1/daemon.log" || true)
  echo "  daemon warnings: $warnings"
  grep " warning " "$out/$1/daemon.log" | head -3 | sed 's/^/    /' || true
}

run no_clients 0
run "clients_$clients" "$clients"

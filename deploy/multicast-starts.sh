#!/usr/bin/env bash
# Repeated daemon starts next to a Cyclone DDS agent that uses multicast (issue 13):
# the Fast DDS 2.9 daemon once aborted in 4 of 21 such starts while one of its writers
# matched the Cyclone reader (OutputTrafficManager.hpp:87, `it != collection_.end()`).
#
#   deploy/multicast-starts.sh [--starts N] [--bin DIR] [--domain D] [--profile XML]
#                              [--cyclone-agents 1|2] [--cyclone-multicast true|spdp]
#                              [--fast-agent] [--order agent-first|daemon-first|alternate]
#                              [--out DIR]
#
# Each start: fleet_cyclone_agents (ids a and b of the doorway scenario, real time; one
# with --cyclone-agents 1) on a Cyclone configuration with AllowMulticast true on lo,
# then a fresh fleet_daemon (and, with --fast-agent and one Cyclone agent, a fleet_agent
# b); once every Cyclone agent logs that its command reader matched the daemon's writer,
# and a second more has passed, the daemon is stopped with SIGINT. A start is an abort
# when the daemon exits with 134 (SIGABRT) or its log holds "Assertion". The Fast DDS
# profile is deploy/fastdds/local_host.xml (UDPv4 whitelisted to 127.0.0.1) unless
# --profile names another.
#
# Why two Cyclone agents: the abort needs two matched readers of one daemon writer that
# share a multicast locator (every multicast Cyclone participant announces
# 239.255.0.1:7401+250*domain); Fast DDS 2.9 then selects that locator instead of their
# unicast ones, opens no output channel for the unicast ones, and asserts when it sends
# the newly matched reader its first messages by unicast. With one Cyclone participant it
# did not occur here (0 of 64 starts). --cyclone-multicast spdp (Cyclone uses multicast for
# participant discovery only and announces no multicast locators) is the Cyclone-side
# workaround, for comparison; the daemon's own is service/dds's unicast-first UDP transport.
# Prints "multicast-starts: N starts, K aborts"; exit 0 when K == 0 and every start matched
# (a start whose Cyclone agents never matched did not test anything), 1 otherwise, 77
# when this machine cannot run it (not root, no ip netns, programs not built), 2 on usage
# errors.
#
# No packet leaves the machine: everything runs in a network namespace made here that
# holds only lo (multicast on, with the multicast route on lo), and every DDS process
# goes through `--exec-in NS`, which checks that it runs inside NS and that NS still
# holds only lo before it execs the process. The namespace, its processes and the
# temporary directory are removed on exit.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
self="$root/deploy/multicast-starts.sh"

# --exec-in NS CMD...: the guard every DDS process of the test goes through.
if [[ "${1:-}" == "--exec-in" ]]; then
  ns="$2"
  shift 2
  source "$root/deploy/netns-guard.sh"
  netns_guard multicast-starts "$ns" lo
  exec "$@"
fi

starts=20
bin="$root/build/bin"
domain=130
profile="$root/deploy/fastdds/local_host.xml"
fast_agent=0
cyclone_agents=2
cyclone_multicast=true
order=agent-first
out=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --starts) starts="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --profile) profile="$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"; shift 2 ;;
    --fast-agent) fast_agent=1; shift ;;
    --cyclone-agents) cyclone_agents="$2"; shift 2 ;;
    --cyclone-multicast) cyclone_multicast="$2"; shift 2 ;;
    --order) order="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,34p' "$0"; exit 0 ;;
    *) echo "multicast-starts: unknown argument $1" >&2; exit 2 ;;
  esac
done
[[ "$starts" =~ ^[0-9]+$ && "$starts" -ge 1 ]] || { echo "multicast-starts: --starts must be >= 1" >&2; exit 2; }
case "$order" in agent-first|daemon-first|alternate) ;; *) echo "multicast-starts: bad --order $order" >&2; exit 2 ;; esac
case "$cyclone_agents" in 1|2) ;; *) echo "multicast-starts: --cyclone-agents must be 1 or 2" >&2; exit 2 ;; esac
case "$cyclone_multicast" in true|spdp) ;; *) echo "multicast-starts: --cyclone-multicast must be true or spdp" >&2; exit 2 ;; esac
if [[ $fast_agent -eq 1 && $cyclone_agents -eq 2 ]]; then
  echo "multicast-starts: --fast-agent takes id b: use it with --cyclone-agents 1" >&2; exit 2
fi
[[ -f "$profile" ]] || { echo "multicast-starts: no Fast DDS profile $profile" >&2; exit 2; }

skip() { echo "multicast-starts: skipped: $*"; exit 77; }
[[ $(id -u) -eq 0 ]] || skip "needs root (network namespaces)"
command -v ip >/dev/null || skip "no ip (iproute2)"
for b in fleet_daemon fleet_agent fleet_cyclone_agent; do
  [[ -x "$bin/$b" ]] || skip "$bin/$b not built (fleet_cyclone_agent needs cyclonedds-dev)"
done
scenario="$root/service/scenarios/doorway.yaml"

ns="fleetmc_$$"
work="$(mktemp -d /tmp/fleet_mcstarts.XXXXXX)"
[[ -n "$out" ]] || out="$work/out"
mkdir -p "$out"

cleanup() {
  set +e
  pids="$(ip netns pids "$ns" 2>/dev/null)"
  [[ -n "$pids" ]] && kill -TERM $pids 2>/dev/null
  for _ in $(seq 20); do [[ -z "$(ip netns pids "$ns" 2>/dev/null)" ]] && break; sleep 0.1; done
  pids="$(ip netns pids "$ns" 2>/dev/null)"
  [[ -n "$pids" ]] && kill -KILL $pids 2>/dev/null
  ip netns del "$ns" 2>/dev/null
  rm -rf "$work"  # the Cyclone configuration, and the logs unless --out is elsewhere
}
trap cleanup EXIT
trap 'exit 130' INT TERM

ip netns add "$ns" 2>/dev/null || skip "cannot create network namespaces here"
ip -n "$ns" link set lo up
ip -n "$ns" link set lo multicast on
ip -n "$ns" route add 224.0.0.0/4 dev lo
links="$(ip -n "$ns" -o link show | awk -F': ' '{print $2}' | tr '\n' ' ')"
[[ "$links" == "lo " ]] || { echo "multicast-starts: namespace $ns has '$links', expected only lo" >&2; exit 1; }

# Cyclone: lo, multicast allowed (SPDP and data to 239.255.0.1), no peer list; the
# fleet's timing (docs/interop.md). Only ever used inside $ns.
cat > "$work/cyclone_multicast.xml" <<EOF
<?xml version="1.0" encoding="UTF-8" ?>
<CycloneDDS>
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" multicast="true"/>
      </Interfaces>
      <AllowMulticast>$cyclone_multicast</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <LeaseDuration>2 s</LeaseDuration>
      <SPDPInterval>0.5 s</SPDPInterval>
    </Discovery>
    <Internal>
      <HeartbeatInterval>50 ms</HeartbeatInterval>
    </Internal>
  </Domain>
</CycloneDDS>
EOF

in_ns=("$(command -v ip)" netns exec "$ns" "$self" --exec-in "$ns")
export FASTRTPS_DEFAULT_PROFILES_FILE="$profile"
export CYCLONEDDS_URI="file://$work/cyclone_multicast.xml"
echo "multicast-starts: namespace $ns (lo only, multicast on), domain $domain, $starts starts," \
     "order $order, Fast DDS profile $profile, $cyclone_agents Cyclone agent(s) with AllowMulticast" \
     "$cyclone_multicast ($CYCLONEDDS_URI), fast agent: $fast_agent, logs in $out"

# stop PID: SIGINT, then SIGKILL after 5 s; returns its exit status.
stop() {
  local pid="$1" rc=0
  kill -INT "$pid" 2>/dev/null || true
  for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  kill -KILL "$pid" 2>/dev/null || true
  wait "$pid" || rc=$?
  return $rc
}

aborts=0
unmatched=0
for i in $(seq "$starts"); do
  first="$order"
  if [[ "$order" == alternate ]]; then
    (( i % 2 )) && first=agent-first || first=daemon-first
  fi
  d_log="$out/daemon_$i.log" f_log="$out/fast_agent_$i.log"
  start_daemon() {
    "${in_ns[@]}" "$bin/fleet_daemon" "$scenario" --domain "$domain" > "$d_log" 2>&1 &
    d_pid=$!
  }
  c_pids=()
  start_cyclone() {
    "${in_ns[@]}" "$bin/fleet_cyclone_agent" --id a --start -2 0.5 --domain "$domain" > "$out/cyclone_a_$i.log" 2>&1 &
    c_pids+=($!)
    if [[ $cyclone_agents -eq 2 ]]; then
      "${in_ns[@]}" "$bin/fleet_cyclone_agent" --id b --start -2 -0.5 --domain "$domain" > "$out/cyclone_b_$i.log" 2>&1 &
      c_pids+=($!)
    fi
  }
  all_matched() {
    grep -q "command reader matched [1-9]" "$out/cyclone_a_$i.log" 2>/dev/null || return 1
    [[ $cyclone_agents -eq 1 ]] || grep -q "command reader matched [1-9]" "$out/cyclone_b_$i.log" 2>/dev/null
  }
  f_pid=""
  if [[ "$first" == agent-first ]]; then start_cyclone; sleep 0.3; start_daemon; else start_daemon; sleep 0.3; start_cyclone; fi
  if [[ $fast_agent -eq 1 ]]; then
    "${in_ns[@]}" "$bin/fleet_agent" --id b --start -2 -0.5 --domain "$domain" > "$f_log" 2>&1 &
    f_pid=$!
  fi
  matched=0
  for _ in $(seq 150); do  # up to 15 s
    all_matched && { matched=1; break; }
    kill -0 "$d_pid" 2>/dev/null || break
    sleep 0.1
  done
  [[ $matched -eq 1 ]] && sleep 1  # the daemon's writers send to the new reader
  d_rc=0
  stop "$d_pid" || d_rc=$?
  [[ -n "$f_pid" ]] && { stop "$f_pid" || true; }
  for p in "${c_pids[@]}"; do stop "$p" || true; done
  verdict="ok"
  if [[ $d_rc -eq 134 ]] || grep -q "Assertion" "$d_log"; then
    verdict="ABORT: $(grep -m1 -o 'Assertion.*' "$d_log" || echo "exit $d_rc")"
    aborts=$((aborts + 1))
  elif [[ $matched -eq 0 ]]; then
    verdict="not matched within 15 s (daemon exit $d_rc)"
    unmatched=$((unmatched + 1))
  fi
  echo "multicast-starts: start $i ($first): daemon exit $d_rc, $verdict"
done

echo "multicast-starts: $starts starts, $aborts aborts"
[[ $unmatched -eq 0 ]] || echo "multicast-starts: $unmatched starts in which the Cyclone agents never matched the daemon"
[[ $aborts -eq 0 && $unmatched -eq 0 ]]

#!/usr/bin/env bash
# Fault tests on a real network: the daemon in one network namespace, the agents
# (and the recorder, fleet_launch) in another, joined by a veth pair whose
# addresses exist only inside the two namespaces. UDP only (no shared memory), so
# every state and command crosses the veth. Faults are applied on the veth ends
# with nftables (random loss, a partition) and, if the kernel has netem, delay; a
# third participant can flood the domain. Everything made here is removed on exit.
#
#   deploy/netfault.sh [--case NAME]... [--scenario FILE] [--bin DIR] [--out DIR]
#                      [--swarm K] [--domain D] [--delay-ms MS] [--loss-seconds S]
#
# Cases (default: loss10 loss30 partition flood):
#   loss10, loss30  10 % or 30 % of the packets of each direction dropped for the
#                   first 45 s (--loss-seconds), then the link heals;
#   partition       every packet dropped for 3 s, 12 s into the run;
#   flood           20k made-up agents' states/s (best effort) for 10 s from a third participant
#                   in the agents' namespace, across the veth;
#   standby         a primary daemon (the daemon's namespace) and a standby (the
#                   agents'), every packet dropped for 3 s, 12 s into the run: the
#                   standby takes command, and the primary, heard again, stands by;
#   clean           no fault.
# Each case runs the scenario (default: a generated 4-agent doorway) in real time
# with three times its time limit, and passes when fleet_launch reports 0 collisions
# (agent-agent and agent-wall) and every agent arrived (standby: and the standby took
# command once, and the primary stepped down). FLEET_STREAM_DELIVERY=reliable
# in the environment makes the stream readers reliable instead of newest-wins (to
# compare). Exit 0 when every case passed, 1 when one failed, 77 when this machine
# cannot run it (not root, no `ip netns`, no nft), printing why.
#
# No packet leaves the namespaces: the DDS profile names only the two veth
# addresses (unicast discovery, no multicast peers, UDP bound to the namespace's
# own address), and every DDS process is started through `--exec-in NS`, which
# checks that it runs inside namespace NS, that NS holds only lo and its veth end,
# before it execs the process.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
self="$root/deploy/netfault.sh"

# --exec-in NS PROFILE CMD...: the guard every DDS process of the test goes through.
if [[ "${1:-}" == "--exec-in" ]]; then
  ns="$2" profile="$3"
  shift 3
  source "$root/deploy/netns-guard.sh"
  netns_guard netfault "$ns" lo "${ns#fleetnf_}v"
  export FASTRTPS_DEFAULT_PROFILES_FILE="$profile"
  exec "$@"
fi

cases=()
scenario=""
bin="$root/build/bin"
out=""
swarm=0
domain=150
delay_ms=0
loss_s=45
while [[ $# -gt 0 ]]; do
  case "$1" in
    --case) cases+=("$2"); shift 2 ;;
    --scenario) scenario="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --swarm) swarm="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --delay-ms) delay_ms="$2"; shift 2 ;;
    --loss-seconds) loss_s="$2"; shift 2 ;;
    -h|--help) sed -n '2,29p' "$0"; exit 0 ;;
    *) echo "netfault: unknown argument $1" >&2; exit 2 ;;
  esac
done
[[ ${#cases[@]} -gt 0 ]] || cases=(loss10 loss30 partition flood)

skip() { echo "netfault: skipped: $*"; exit 77; }
[[ $(id -u) -eq 0 ]] || skip "needs root (network namespaces, nftables)"
command -v ip >/dev/null || skip "no ip (iproute2)"
command -v nft >/dev/null || skip "no nft (nftables; deploy/install-deps.sh installs it)"
for b in fleet_daemon fleet_launch fleet_scenario fleet_bench_dds; do
  [[ -x "$bin/$b" ]] || { echo "netfault: $bin/$b not built" >&2; exit 2; }
done

# Names unique to this run; addresses from 198.18.0.0/15 (RFC 2544, benchmarking),
# assigned only inside the namespaces.
tag="$$"
nsd="fleetnf_d$tag" nsa="fleetnf_a$tag"
vd="d${tag}v" va="a${tag}v"
ipd="198.18.$((tag % 250)).1" ipa="198.18.$((tag % 250)).2"
work="$(mktemp -d /tmp/fleet_netfault.XXXXXX)"
[[ -n "$out" ]] || out="$work/out"
mkdir -p "$out"

cleanup() {
  set +e
  for ns in "$nsd" "$nsa"; do
    pids="$(ip netns pids "$ns" 2>/dev/null)"
    [[ -n "$pids" ]] && kill -TERM $pids 2>/dev/null
  done
  sleep 0.5
  for ns in "$nsd" "$nsa"; do
    pids="$(ip netns pids "$ns" 2>/dev/null)"
    [[ -n "$pids" ]] && kill -KILL $pids 2>/dev/null
    ip netns del "$ns" 2>/dev/null  # takes its veth end, and so the pair, with it
  done
  rm -rf "$work/profiles"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

ip netns add "$nsd" || skip "cannot create network namespaces here"
ip netns add "$nsa"
# Created inside the daemon's namespace, one end moved to the agents' one: neither
# end ever exists in the host namespace.
ip -n "$nsd" link add "$vd" type veth peer name "$va" netns "$nsa"
ip -n "$nsd" addr add "$ipd/30" dev "$vd"
ip -n "$nsa" addr add "$ipa/30" dev "$va"
for ns in "$nsd" "$nsa"; do ip -n "$ns" link set lo up; done
ip -n "$nsd" link set "$vd" up
ip -n "$nsa" link set "$va" up
# The kernel reports the carrier (operstate UP) a moment after both ends are up;
# until then Fast DDS does not list the address and refuses its whitelist.
for _ in $(seq 100); do
  ip -n "$nsd" -o link show "$vd" | grep -q "state UP" && ip -n "$nsa" -o link show "$va" | grep -q "state UP" && break
  sleep 0.05
done
# Each namespace drops its share of what arrives on its veth end.
for pair in "$nsd:$vd" "$nsa:$va"; do
  ns="${pair%%:*}" dev="${pair#*:}"
  ip netns exec "$ns" nft -f - <<EOF
table inet fleetnf {
  chain faults { }
  chain input { type filter hook input priority 0; policy accept; iifname "$dev" jump faults; }
}
EOF
done
netem="no"
if [[ "$delay_ms" != 0 ]]; then
  if ip netns exec "$nsd" tc qdisc add dev "$vd" root netem delay "${delay_ms}ms" 2>/dev/null &&
     ip netns exec "$nsa" tc qdisc add dev "$va" root netem delay "${delay_ms}ms" 2>/dev/null; then
    netem="yes"
  else
    echo "netfault: this kernel has no netem: no added delay"
  fi
fi

# One profile per namespace: UDPv4 bound to the namespace's own address, unicast
# discovery to exactly the two addresses (participant ids 0-31 each).
mkdir -p "$work/profiles"
profile() {  # own-address
  cat <<EOF
<?xml version="1.0" encoding="UTF-8" ?>
<dds>
  <profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>netfault_udpv4</transport_id>
        <type>UDPv4</type>
        <maxMessageSize>65500</maxMessageSize>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList><address>$1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="netfault" is_default_profile="true">
      <rtps>
        <builtin>
          <initialPeersList>
            <locator><udpv4><address>$ipd</address></udpv4></locator>
            <locator><udpv4><address>$ipa</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <userTransports><transport_id>netfault_udpv4</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
EOF
}
profile "$ipd" > "$work/profiles/daemon.xml"
profile "$ipa" > "$work/profiles/agents.xml"
in_d=("$(command -v ip)" netns exec "$nsd" "$self" --exec-in "$nsd" "$work/profiles/daemon.xml")
in_a=(ip netns exec "$nsa" "$self" --exec-in "$nsa" "$work/profiles/agents.xml")

if [[ -z "$scenario" ]]; then
  scenario="$work/doorway_4.yaml"
  "$bin/fleet_scenario" generate --kind doorway --agents 4 --seed 1 -o "$scenario" >/dev/null
fi
# A lossy link slows the fleet down (commands expire, agents brake, margins grow):
# the cases give it three times the scenario's time limit to arrive.
limit="$(sed -n 's/^  time_limit: *\([0-9.]*\).*/\1/p' "$scenario" | head -1)"
if [[ -n "$limit" ]]; then
  cp "$scenario" "$work/scenario.yaml"
  scenario="$work/scenario.yaml"
  sed -i "s/^  time_limit: *[0-9.]*/  time_limit: $(awk -v l="$limit" 'BEGIN { print 3 * l }')/" "$scenario"
fi
echo "netfault: daemon in $nsd ($ipd), agents in $nsa ($ipa), veth $vd/$va, netem delay: $netem;" \
     "scenario $scenario; output in $out"

set_faults() {  # nft statement for every packet of both directions, or "" for none
  for pair in "$nsd" "$nsa"; do
    ip netns exec "$pair" nft flush chain inet fleetnf faults
    [[ -n "$1" ]] && ip netns exec "$pair" nft add rule inet fleetnf faults "$1"
  done
  return 0
}

failed=0
summary=()
run_case() {
  local name="$1" json="$out/$1.json" log="$out/$1.log" extra=()
  [[ "$swarm" -gt 0 ]] && extra=(--swarm "$swarm")
  [[ "$name" == standby ]] && extra+=(--standby --standby-prefix none)  # the standby beside the agents
  case "$name" in
    loss10) set_faults "numgen random mod 100 < 10 drop" ;;
    loss30) set_faults "numgen random mod 100 < 30 drop" ;;
    *) set_faults "" ;;
  esac
  "${in_a[@]}" "$bin/fleet_launch" "$scenario" --realtime --domain "$domain" "${extra[@]}" \
      --daemon-prefix "${in_d[*]}" --out-dir "$out/$name" --json "$json" > "$log" 2>&1 &
  local launch=$!
  case "$name" in
    loss10|loss30)  # the fault lasts loss_s, then the link heals
      for _ in $(seq "$loss_s"); do kill -0 "$launch" 2>/dev/null || break; sleep 1; done
      set_faults ""; echo "netfault: $name: loss off after ${loss_s} s" ;;
    partition|standby)
      sleep 12; set_faults "drop"; echo "netfault: partition on";
      sleep 3; set_faults ""; echo "netfault: partition off" ;;
    flood)
      # It stays (silent) until the run is over: its departure mid-run could deadlock
      # the recorder in Fast DDS 2.9 (upstream issue 6502; fleet_bench_dds.cpp, flood).
      sleep 8
      "${in_a[@]}" "$bin/fleet_bench_dds" --flood 20000 --seconds 10 --linger --domain "$domain" \
          > "$out/flood_sender.log" 2>&1 &
      flooder=$!
      for _ in $(seq 20); do grep -q "^flood" "$out/flood_sender.log" 2>/dev/null && break; sleep 1; done
      grep -h "^flood" "$out/flood_sender.log" || true ;;
  esac
  local rc=0
  wait "$launch" || rc=$?
  if [[ -n "${flooder:-}" ]]; then kill -TERM "$flooder" 2>/dev/null || true; wait "$flooder" 2>/dev/null || true; flooder=""; fi
  set_faults ""
  if ! grep -q '^  success' "$log"; then
    echo "netfault: $name: no summary (fleet_launch rc $rc); see $log"; tail -5 "$log"; failed=1; return
  fi
  local line verdict=FAIL
  [[ $rc -eq 0 ]] && verdict=PASS  # fleet_launch: 0 = all arrived, no collision, nothing missing
  if [[ "$name" == standby ]]; then  # who commands: the standby once, the primary stood by
    local took stepped
    took="$(grep -c 'took over command' "$out/$name/standby.log" || true)"
    stepped="$(grep -c 'stepped down to standby' "$out/$name/daemon.log" || true)"
    echo "netfault: standby: the standby took command $took times, the primary stepped down $stepped times"
    [[ "$took" == 1 && "$stepped" == 1 ]] || verdict=FAIL
  fi
  line="$verdict  $name  $(grep -m1 '^  success' "$log" | sed 's/^ *success *//')"
  line+="; min separation $(grep -m1 '^  min separation' "$log" | awk '{print $3, "m"}')"
  line+="; latency $(grep -m1 '^  state-to-command' "$log" | sed 's/^ *state-to-command *//; s/ over.*//')"
  echo "netfault: $line"
  summary+=("$line")
  [[ "$line" == PASS* ]] || failed=1
}

for c in "${cases[@]}"; do
  case "$c" in
    loss10|loss30|partition|flood|standby|clean) run_case "$c"; domain=$((domain + 1)) ;;
    *) echo "netfault: unknown case $c" >&2; exit 2 ;;
  esac
done
printf '%s\n' "${summary[@]}"
exit $failed

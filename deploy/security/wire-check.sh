#!/usr/bin/env bash
# What a passive listener on the network learns from a fleet, with DDS Security on and
# off (docs/security.md, "What the wire still shows"). Runs the 2-agent doorway in
# lockstep twice on one domain, secured and not, captures each run's UDP on the
# loopback interface (nothing leaves the machine: the fleet uses
# deploy/fastdds/local_host.xml) and searches the captured bytes for what the fleet
# says. Exit 0 when the secured capture shows exactly what docs/security.md says it
# shows and hides the rest, and the open capture shows everything (the control: a
# capture that saw nothing would pass the rest); 1 otherwise; 77 (skipped) without
# root or tcpdump (deploy/install-deps.sh installs it).
#
#   deploy/security/wire-check.sh [--bin build/bin] [--domain 137] [--out DIR] [--keep]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="$root/build/bin" domain=137 out="" keep=0
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) bin="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --keep) keep=1; shift ;;
    *) echo "wire-check: unknown option $1" >&2; exit 2 ;;
  esac
done
if [ "$(id -u)" -ne 0 ]; then echo "wire-check: skipped: capturing on lo needs root"; exit 77; fi
if ! command -v tcpdump >/dev/null; then echo "wire-check: skipped: no tcpdump (deploy/install-deps.sh)"; exit 77; fi
[ -x "$bin/fleet_launch" ] || { echo "wire-check: no $bin/fleet_launch (build first)" >&2; exit 1; }
if [ -z "$out" ]; then out="$(mktemp -d /tmp/fleet-wire-check.XXXXXX)"; fi
mkdir -p "$out"
cleanup() {
  [ -n "${dump:-}" ] && kill "$dump" 2>/dev/null || true
  if [ "$keep" -eq 0 ]; then rm -rf "$out/pki"; fi
}
trap cleanup EXIT
export FASTRTPS_DEFAULT_PROFILES_FILE="$root/deploy/fastdds/local_host.xml"
scenario="$root/service/scenarios/doorway.yaml"
"$root/deploy/security/make-fleet-pki.sh" "$out/pki" --scenario "$scenario" >"$out/pki.log" 2>&1

# RTPS ports of one domain (PB 7400, DG 250): every port this fleet uses, and only those.
lo=$((7400 + 250 * domain)) hi=$((7400 + 250 * domain + 249))
capture() {  # NAME, then the launcher's extra options
  local name="$1"; shift
  tcpdump -i lo -n -s 0 -U -w "$out/$name.pcap" "udp portrange $lo-$hi" 2>"$out/$name.tcpdump.log" &
  dump=$!
  # tcpdump says "listening on lo" once its socket is open: start the fleet after.
  for _ in $(seq 100); do grep -q "listening on" "$out/$name.tcpdump.log" 2>/dev/null && break; sleep 0.05; done
  if ! "$bin/fleet_launch" "$scenario" --domain "$domain" --out-dir "$out/$name" "$@" >"$out/$name.log" 2>&1; then
    echo "wire-check: the $name fleet failed (log: $out/$name.log)" >&2
    tail -5 "$out/$name.log" >&2
    exit 1
  fi
  sleep 0.2
  kill "$dump"; wait "$dump" 2>/dev/null || true
  dump=""
}
capture secured --security "$out/pki"
capture open

rc=0
python3 - "$out/secured.pcap" "$out/open.pcap" <<'EOF' || rc=$?
import sys
secured, opened = (open(p, 'rb').read() for p in sys.argv[1:3])
# (what, bytes, where it is carried, shown with security on?, must the open wire show it?)
# -- docs/security.md's table. The open run is the control: what it must show and the
# secured one hides proves the capture saw the fleet. Partitions exist only when secured,
# credentials too.
markers = [
    ("participant name of the daemon", b"fleet_daemon", "SPDP: PID_ENTITY_NAME", True, True),
    ("participant name of agent a", b"fleet_agent_a", "SPDP: PID_ENTITY_NAME", True, True),
    ("agent a's subject name", b"CN=agent-a", "SPDP: identity token (dds.cert.sn)", True, False),
    ("the identity CA's subject name", b"CN=fleet identity CA", "SPDP: identity token (dds.ca.sn)", True, False),
    ("agent a's granted partition", b"<partition>agent/a</partition>", "handshake: permissions document", True, False),
    ("a granted topic", b"<topic>fleet/agent_state</topic>", "handshake: permissions document", True, False),
    ("a topic name in discovery", b"fleet/agent_state\x00", "SEDP: PID_TOPIC_NAME", False, True),
    ("the state's type name", b"AgentState", "SEDP: PID_TYPE_NAME", False, True),
    ("the command's type name", b"AgentCommand", "SEDP: PID_TYPE_NAME", False, True),
    ("agent a's partition in discovery", b"agent/a\x00", "SEDP: PID_PARTITION", False, False),
    ("the world's name", b"doorway\x00", "fleet/world data", False, True),
]
bad = 0
print(f"{'what':34} {'carried in':36} {'secured':>8} {'open':>6}  verdict")
for what, needle, where, shown, control in markers:
    s, o = secured.count(needle), opened.count(needle)
    verdict = "as documented"
    if (s > 0) != shown:
        verdict = "NOT as documented (" + ("shown" if s else "hidden") + ")"
        bad += 1
    if control and o == 0:
        verdict += "; the open capture lacks it: broken capture?"
        bad += 1
    print(f"{what:34} {where:36} {s:>8} {o:>6}  {verdict}")
print(f"captured {len(secured)} bytes secured, {len(opened)} open")
sys.exit(1 if bad else 0)
EOF
echo "wire-check: $([ $rc -eq 0 ] && echo PASS || echo FAIL) (captures in $out)"
exit $rc

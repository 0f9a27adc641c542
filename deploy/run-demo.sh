#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the built-in default
# scenario (the 2-agent doorway) as a fleet over Fast DDS: the fleet_daemon and one
# fleet_agent process per agent, in lockstep, then prints the doorway metrics and
# writes CSV, SVG and process logs under ./out/. Fast DDS traffic stays on this host
# (deploy/fastdds/local_host.xml) unless FASTRTPS_DEFAULT_PROFILES_FILE is set.
# With --secure (first), the fleet runs with DDS Security (docs/security.md): credentials
# for the scenario's agents are made under ./out/fleet-pki (kept between runs) and
# every process presents its own.
# With --view (first), the daemon serves its live web view on 127.0.0.1:8080
# (FLEET_VIEW_PORT): the run goes at the scenario's own pace (lockstep, 20 ticks/s),
# the page's URL with the token for goals is printed, and the fleet keeps running
# for goals from the page or fleet_ctl until Ctrl-C (docs/operations.md).
#   deploy/run-demo.sh [--secure] [--view] [SCENARIO] [extra fleet_launch options, e.g. --realtime]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
secure=()
view=()
while [ $# -gt 0 ]; do
  case "$1" in
    --secure) secure=(--security "$root/out/fleet-pki"); shift ;;
    --view) view=(--pace 20 --http "127.0.0.1:${FLEET_VIEW_PORT:-8080}" --hold); shift ;;
    *) break ;;
  esac
done
scenario="${1:-$root/service/scenarios/doorway.yaml}"
shift || true
"$root/deploy/build.sh"
if [ ${#secure[@]} -gt 0 ]; then
  "$root/deploy/security/make-fleet-pki.sh" "$root/out/fleet-pki" --scenario "$scenario"
fi
# Keep the demo on this host (UDP on 127.0.0.1; no multicast on the
# LAN) unless the caller chose a Fast DDS profile.
export FASTRTPS_DEFAULT_PROFILES_FILE="${FASTRTPS_DEFAULT_PROFILES_FILE:-$root/deploy/fastdds/local_host.xml}"
"$root/build/bin/fleet_scenario" check "$scenario"
exec "$root/build/bin/fleet_launch" "$scenario" --controller spgp --seed 1 --domain "${FLEET_DOMAIN:-42}" \
  --out-dir "$root/out" "${secure[@]}" "${view[@]}" "$@"

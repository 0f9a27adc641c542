#!/usr/bin/env bash
# Regenerates every table and plot of docs/results.md: Table I (SBC, ORCA,
# NH-TTC, SPGP and the SPGP that gives way on the four mini-games), the
# perturbation-radius sweep and the scalability search (two-lane and dense
# layouts), 10 seeds each, and the
# lifelong warehouses (fleet size x load, SPGP and ORCA). Builds
# first. About 6 minutes on 2 cores (the lifelong sweep takes 5).
# Extra options go to fleet_experiments (see --help), e.g. --only table1.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/deploy/build.sh"
cd "$root"
exec build/bin/fleet_experiments --doc docs/results.md --figures docs/figures --jobs "$(nproc)" "$@"

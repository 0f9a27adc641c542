#!/usr/bin/env bash
# Regenerates every table and plot of docs/results.md: Table I (SBC, ORCA,
# NH-TTC, SPGP and the SPGP that gives way on the four mini-games), the
# perturbation-radius sweep and the scalability search, 10 seeds each. Builds
# first. About a minute on 2 cores.
# Extra options go to fleet_experiments (see --help), e.g. --only table1.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/deploy/build.sh"
cd "$root"
exec build/bin/fleet_experiments --doc docs/results.md --figures docs/figures --jobs "$(nproc)" "$@"

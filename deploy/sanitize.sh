#!/usr/bin/env bash
# The fast suite under AddressSanitizer + UndefinedBehaviorSanitizer: builds the core,
# tool, idl and in-process DDS unit tests (and the tools they run) and the fuzz corpus replays with
# -DFLEET_SANITIZE=ON into build-asan/ (gcc; any report fails its test), then runs
# ctest on them. Leaves out what needs real DDS traffic or a long time: the DDS
# integration tests (label dds) and the network fault test (label netfault).
#   deploy/sanitize.sh [--build DIR]   (default build-asan)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$root/build-asan"
if [ "${1:-}" = "--build" ]; then build=$2; fi
"$root/deploy/install-deps.sh"
start=$(date +%s)
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFLEET_SANITIZE=ON >/dev/null
# The tests' executables, and the tools the tool tests run (experiments_smoke,
# scenario_exit_codes).
targets=(core_tests core_allocation_tests tool_tests idl_roundtrip_test dds_unit_tests
         fuzz_scenario_replay fuzz_wire_replay fuzz_controller_replay
         fleet_experiments fleet_scenario fleet_sim fleet_launch)
cmake --build "$build" -j "$(nproc)" --target "${targets[@]}"
built=$(date +%s)
# Stack traces for UBSan, and a report is an error however the test ends.
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
cd "$build"
# Targets not built above register a failing <target>_NOT_BUILT test: not ours to run.
rc=0
ctest --output-on-failure -j "$(nproc)" --timeout 1200 -LE 'dds|netfault' -E '_NOT_BUILT$' || rc=$?
echo "sanitize: build $((built - start)) s, tests $(($(date +%s) - built)) s, ctest exit $rc"
exit "$rc"

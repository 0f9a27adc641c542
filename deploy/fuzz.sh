#!/usr/bin/env bash
# Builds the libFuzzer harnesses of tests/fuzz (clang-15, ASan+UBSan) into build-fuzz/
# and runs each for a bounded time, one after the other, from a working corpus seeded
# with tests/fuzz/corpus/<harness>/. Prints per harness the executions, exec/s and
# whether it crashed; exits 1 when one did (the input is in build-fuzz/fuzz/artifacts/).
# docs/fuzzing.md says how to minimize a crash and keep it as a regression test.
#
#   deploy/fuzz.sh [--seconds S] [--only NAME] [--build DIR]
#     --seconds S  time per harness (default 60)
#     --only NAME  one harness: scenario, wire or controller
#     --build DIR  build tree (default build-fuzz)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds=60 only="" build="$root/build-fuzz"
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    *) echo "usage: $0 [--seconds S] [--only scenario|wire|controller] [--build DIR]" >&2; exit 2 ;;
  esac
done
harnesses=(scenario wire controller)
if [ -n "$only" ]; then
  [[ " ${harnesses[*]} " == *" $only "* ]] || { echo "fuzz: no harness '$only' (${harnesses[*]})" >&2; exit 2; }
  harnesses=("$only")
fi
# Bytes per input: a few shipped scenarios' worth of YAML; a World with dozens of
# walls; a controller program of 8 agents and 48 ticks with room to spare.
declare -A max_len=([scenario]=4096 [wire]=2048 [controller]=512)

"$root/deploy/install-deps.sh" --fuzz
CC=clang-15 CXX=clang++-15 cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DFLEET_FUZZ=ON -DFLEET_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target "${harnesses[@]/#/fuzz_}"

crashed=0
for h in "${harnesses[@]}"; do
  work="$build/fuzz/corpus/$h" artifacts="$build/fuzz/artifacts/$h" log="$build/fuzz/$h.log"
  mkdir -p "$work" "$artifacts"
  cp -n "$root/tests/fuzz/corpus/$h/"* "$work/"  # keeps what earlier runs found
  rc=0
  # A unit over 20 s is a hang; leaks count as crashes (libFuzzer's default).
  "$build/bin/fuzz_$h" -max_total_time="$seconds" -max_len="${max_len[$h]}" -timeout=20 \
    -print_final_stats=1 -artifact_prefix="$artifacts/" "$work" >"$log" 2>&1 || rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  if [ "$rc" -eq 0 ]; then
    verdict="no crash"
  else
    crashed=1
    artifact=$(grep -o "Test unit written to .*" "$log" | tail -1 | sed 's/Test unit written to //')
    verdict="CRASHED (rc $rc): ${artifact:-see $log}"
    grep -m1 -E "ERROR: |runtime error|check failed|terminate called|==ERROR" "$log" || true
  fi
  printf 'fuzz %-10s %6ss  %10s executions  %6s exec/s  corpus %4s  %s\n' "$h" "$seconds" "${execs:-?}" \
    "${rate:-?}" "$(ls "$work" | wc -l)" "$verdict"
done
exit "$crashed"

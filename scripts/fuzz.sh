#!/usr/bin/env bash
# Builds the libFuzzer targets (the board protocol's, the control socket's) with clang (tests/fuzz,
# a CMake project of its own) and runs each from its committed seed corpus for a bounded time:
# FUZZ_SECONDS each (default 30).
# New inputs go to a scratch corpus, so the committed one changes only by hand. A crash fails.
#   Usage: scripts/fuzz.sh [target...]      (default: every target)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-30}
build=build/fuzz
targets=("$@")
((${#targets[@]})) || targets=(can_codec_fuzz can_bus_fuzz control_request_fuzz)

CXX=clang++ cmake -S tests/fuzz -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" --parallel 2 --target "${targets[@]}"
for target in "${targets[@]}"; do
  scratch=$(mktemp -d)
  trap 'rm -rf "$scratch"' EXIT
  echo "== $target: ${seconds} s from tests/fuzz/corpus/$target"
  status=0
  max_len=1300  # a few CAN frames; the control socket's inputs are request lines
  [[ $target != control_request_fuzz ]] || max_len=4096
  "$build/$target" -max_total_time="$seconds" -max_len="$max_len" -print_final_stats=1 \
    -artifact_prefix="$build/$target-" "$scratch" "tests/fuzz/corpus/$target" >"$scratch.log" 2>&1 ||
    status=$?
  # libFuzzer's progress lines hidden; the outcome and any finding shown.
  grep -E '^(Done|stat::number_of_executed_units|==[0-9]+==ERROR|SUMMARY|artifact_prefix)' \
    "$scratch.log" || true
  if ((status != 0)); then
    tail -30 "$scratch.log" >&2
    rm -f "$scratch.log"
    echo "fuzz: $target failed (exit $status; the input is in $build/$target-*)" >&2
    exit 1
  fi
  rm -f "$scratch.log"
  rm -rf "$scratch"
  trap - EXIT
done

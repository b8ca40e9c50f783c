#!/usr/bin/env bash
# The whole reproduction (docs/reproducing.md): the experiments' grid (scripts/experiments.sh,
# 79 runs, tables and figures) and the ILC's (scripts/ilc-experiments.sh, 49 runs and its table)
# at the same time, each with its JOBS workers. Run one after the other, each grid's last runs
# and its tables and figures leave a core idle; side by side the other grid's runs fill it (four
# CPU-bound processes on two cores cost no more CPU than two: docs/performance.md).
#
#   scripts/reproduce.sh [RESULTS_DIR]      default: results/ (the ILC's in RESULTS_DIR/ilc/)
#
# Environment: as the two scripts (JOINTD, JOBS, ENGINE, PYTHON, PLUGIN_DIR, CYCLES). Each
# script's output goes to RESULTS_DIR/{experiments,ilc-experiments}.out; prints the wall clock
# and the CPU seconds of the whole.
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(realpath -m "${1:-results}")
mkdir -p "$out"
start=$EPOCHREALTIME
scripts/experiments.sh "$out" >"$out/experiments.out" 2>&1 &
experiments=$!
scripts/ilc-experiments.sh "$out/ilc" >"$out/ilc-experiments.out" 2>&1 &
ilc=$!
failed=0
wait "$experiments" || { echo "reproduce: experiments.sh failed; see $out/experiments.out" >&2; failed=1; }
wait "$ilc" || { echo "reproduce: ilc-experiments.sh failed; see $out/ilc-experiments.out" >&2; failed=1; }
times >"$out/.times"  # the builtin in this shell: its second line is the children's CPU
awk -v a="$start" -v b="$EPOCHREALTIME" -v cpu="$(tail -1 "$out/.times")" \
  'BEGIN { printf "reproduce: both grids in %.1f s wall, %s CPU (user, system)\n", b - a, cpu }'
rm -f "$out/.times"
echo "reproduce: tables in $out/tables.md and $out/ilc/table.md, figures in $out/figures/"
exit $failed

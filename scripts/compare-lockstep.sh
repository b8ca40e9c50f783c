#!/usr/bin/env bash
# Checks that a refactor kept behaviour: runs the same lockstep configs through two jointd
# binaries and compares what they did — every telemetry row byte for byte in the columns both
# binaries write (by header name: a build that adds columns, e.g. the feet's load cells, is
# compared on the old ones and the added ones are listed) and the report's figures (joints,
# cycles, supervisor, fall; not wall times, the stage timing or counters' names) — exactly.
#
#   scripts/compare-lockstep.sh BEFORE_JOINTD AFTER_JOINTD [CONFIG...]
#
# Default configs: the crouch with FAM off, the project FAM, the paper's FAM, the ILC, the 5 kg
# load and walking with FAM, each for 8 cycles. Each binary finds its plugins beside it
# (../plugins of its build tree). Exit 0 when every run is identical; a difference is named: the
# first telemetry row and column that differ, or the report figures' diff.
#
# A change of the config format: BEFORE_TREE=DIR runs the BEFORE binary on the same configs of
# that source tree (e.g. a checkout of the branch point), the AFTER binary on this tree's.
set -euo pipefail
cd "$(dirname "$0")/.."
before=$(realpath "$1")
after=$(realpath "$2")
shift 2
configs=("$@")
if ((${#configs[@]} == 0)); then
  for name in crouch-off crouch-fam crouch-fam-paper ilc-crouch load-fam walk-fam; do
    configs+=("config/experiments/$name.yaml")
  done
fi
duration=${DURATION:-66}
before_tree=$(realpath "${BEFORE_TREE:-.}")
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

run() {  # binary, config, folder
  local plugins
  plugins=$(dirname "$(dirname "$1")")/plugins
  mkdir -p "$3"
  "$1" --plugin-dir "$plugins" --config "$2" --lockstep --duration "$duration" \
    --report "$3/report.json" --telemetry "$3/telemetry.csv" --log-level warn >/dev/null 2>"$3/log"
}

figures() {  # the report's behaviour, without timing (wall times, stage_timing) or counter names
  python3 -c '
import json, sys
r = json.load(open(sys.argv[1]))
keep = {k: r[k] for k in ("joints", "cycles", "steady_cycles", "fell", "cycle_summary")}
keep["supervisor"] = {k: r["supervisor"][k] for k in
                      ("checkpoints", "rollbacks", "rebaselines", "guard_trips", "frozen_joints")}
print(json.dumps(keep, sort_keys=True, indent=1))' "$1"
}

# The telemetry of both runs, byte for byte in the columns both have; prints what one adds.
same_telemetry() {
  python3 -c '
import csv, sys
def read(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]
(h1, r1), (h2, r2) = read(sys.argv[1]), read(sys.argv[2])
common = [c for c in h1 if c in h2]
if not common:
    sys.exit("no column in both")
if len(r1) != len(r2):
    sys.exit(f"{len(r1)} rows before, {len(r2)} after")
i1 = [h1.index(c) for c in common]
i2 = [h2.index(c) for c in common]
for row, (a, b) in enumerate(zip(r1, r2), start=1):
    for c, j1, j2 in zip(common, i1, i2):
        if a[j1] != b[j2]:
            sys.exit(f"row {row}, {c}: {a[j1]} before, {b[j2]} after")
only = [c for c in h1 if c not in h2] + [c for c in h2 if c not in h1]
if only:
    print(f"{len(common)} common columns compared, not in both: {len(only)} ({only[0]} ...)")' "$1" "$2"
}

failed=0
for config in "${configs[@]}"; do
  name=$(basename "$config" .yaml)
  run "$before" "$before_tree/$config" "$out/before/$name" &
  run "$after" "$config" "$out/after/$name"
  wait
  if ! columns=$(same_telemetry "$out/before/$name/telemetry.csv" \
    "$out/after/$name/telemetry.csv" 2>&1); then
    echo "DIFFERENT: $name (telemetry: $columns)"; failed=1
  elif ! diff <(figures "$out/before/$name/report.json") <(figures "$out/after/$name/report.json") \
       >"$out/$name.diff"; then
    echo "DIFFERENT: $name (report figures)"; head -20 "$out/$name.diff"; failed=1
  else
    echo "identical: $name ($(wc -l <"$out/after/$name/telemetry.csv") telemetry rows${columns:+; $columns})"
  fi
done
exit $failed

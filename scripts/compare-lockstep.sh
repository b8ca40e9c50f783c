#!/usr/bin/env bash
# Checks that a refactor kept behaviour: runs the same lockstep configs through two jointd
# binaries and compares what they did — every telemetry row byte for byte and the report's
# figures (joints, cycles, supervisor, fall; not wall times or counters' names) — exactly.
#
#   scripts/compare-lockstep.sh BEFORE_JOINTD AFTER_JOINTD [CONFIG...]
#
# Default configs: the crouch with FAM off, the project FAM, the paper's FAM, the ILC, the 5 kg
# load and walking with FAM, each for 8 cycles. Each binary finds its plugins beside it
# (../plugins of its build tree). Exit 0 when every run is identical.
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

figures() {  # the report's behaviour, without timing or counter names
  python3 -c '
import json, sys
r = json.load(open(sys.argv[1]))
keep = {k: r[k] for k in ("joints", "cycles", "steady_cycles", "fell", "cycle_summary")}
keep["supervisor"] = {k: r["supervisor"][k] for k in
                      ("checkpoints", "rollbacks", "rebaselines", "guard_trips", "frozen_joints")}
print(json.dumps(keep, sort_keys=True, indent=1))' "$1"
}

failed=0
for config in "${configs[@]}"; do
  name=$(basename "$config" .yaml)
  run "$before" "$before_tree/$config" "$out/before/$name" &
  run "$after" "$config" "$out/after/$name"
  wait
  if cmp -s "$out/before/$name/telemetry.csv" "$out/after/$name/telemetry.csv" &&
     diff <(figures "$out/before/$name/report.json") <(figures "$out/after/$name/report.json") \
       >"$out/$name.diff"; then
    echo "identical: $name ($(wc -l <"$out/after/$name/telemetry.csv") telemetry rows)"
  else
    echo "DIFFERENT: $name"; head -20 "$out/$name.diff"; failed=1
  fi
done
exit $failed

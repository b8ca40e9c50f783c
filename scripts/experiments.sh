#!/usr/bin/env bash
# Reproduces the paper's experiments (docs/reproducing.md): every run of config/experiments/ and
# the parameter sweeps, in lockstep through the real jointd binary, as grid studies of jointd-tune
# with two workers, then the tables and figures (scripts/plot_results.py).
#
#   scripts/experiments.sh [RESULTS_DIR]      default: results/
#
# Writes RESULTS_DIR/<run>/{report.json,telemetry.csv,log.txt} (a sweep point is
# <sweep>/<value>/, with its generated config.yaml), RESULTS_DIR/tables.md and
# RESULTS_DIR/figures/*.{png,svg}. Environment: JOINTD (the binary, default the release build),
# PLUGIN_DIR (searched for the controller plugins first), JOBS (workers, default 2), PYTHON,
# ENGINE (simbody, default, or mujoco: every run on MuJoCo, config/hal/mujoco.yaml included).
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(realpath -m "${1:-results}")
export JOINTD=$(realpath "${JOINTD:-build/release/daemon/jointd}")
jobs=${JOBS:-2}
plugin_args=()
[[ -n ${PLUGIN_DIR:-} ]] && plugin_args=(--plugin-dir "$(realpath "$PLUGIN_DIR")")
case ${ENGINE:-simbody} in
  simbody) ;;
  mujoco) plugin_args+=(--include "$PWD/config/hal/mujoco.yaml") ;;
  *) echo "experiments: ENGINE is simbody or mujoco, not $ENGINE" >&2; exit 1 ;;
esac
if [[ ! -x $JOINTD ]]; then
  echo "experiments: no jointd at $JOINTD; build it first: ./scripts/build.sh" >&2
  exit 1
fi

# The runs and sweeps are grid studies of jointd-tune (config/studies/experiments/, tools/tune/):
# its local workers run every point once into the folders plot_results.py reads, the study's own
# files (journal, trials.csv, summary.md) going to RESULTS_DIR/.studies/<study>/.
studies=(runs sweep-delay sweep-delay-paper sweep-phase-sets sweep-error-sets sweep-alpha
         sweep-alpha-paper)

elapsed() { awk -v a="$start" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.1f", b - a }'; }

mkdir -p "$out"
echo "experiments: ${#studies[@]} studies, $jobs workers each, on ${ENGINE:-simbody}, into $out"
start=$EPOCHREALTIME
for study in "${studies[@]}"; do
  "${PYTHON:-/usr/bin/python3}" tools/tune/jointd-tune run "config/studies/experiments/$study.yaml" \
    --workers "$jobs" --dir "$out/.studies/$study" --runs-dir "$out" --jointd "$JOINTD" \
    "${plugin_args[@]}" --strict --no-plots
done
runs_s=$(elapsed)
echo "experiments: runs took $runs_s s wall"

# Debian's interpreter, where python3-matplotlib is installed (one earlier in PATH may lack it).
"${PYTHON:-/usr/bin/python3}" scripts/plot_results.py "$out" --runs-wall-s "$runs_s"
echo "experiments: all done in $(elapsed) s wall; tables: $out/tables.md"

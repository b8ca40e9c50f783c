#!/usr/bin/env bash
# The runs behind docs/results.md's fading leak (section 6) and slowed supervisor (section 11):
# lockstep jointd runs into RESULTS (default results/self-tuning/), one report per run, then
# scripts/self_tuning_table.py prints their tables.
#
#   scripts/self-tuning-experiments.sh [fading|slowdown|all] [RESULTS]
#
# fading: the crouch (19 cycles) and the eight gaits of section 6 (periods 6 and 7 s, sways 5 and
# 6 deg, lifts 4 and 6 deg; 60 cycles each) with learning off, the default FAM, the default FAM
# with its leak fading as the motion repeats (fam.leak_repeat_ratio), that FAM on the four roll
# joints too, and the rolls with a fading-leak FAM of their own (the crouch with it as well). slowdown: the paper's FAM under the supervisor over 60 crouch cycles without
# the slow-down, with it as the project's configs have it and with its opt-in triggers too, and
# the default FAM and the ILC on the crouch, the load and stepping (19 cycles) as configured (the
# slow-down on), with it off, and with each opt-in trigger (supervisor.slow_on_rise,
# slow_on_shrink).
# JOBS (default 2) runs at a time, each at nice 5. JOINTD (default build/release/daemon/jointd).
set -euo pipefail
cd "$(dirname "$0")/.."
what=${1:-all}
out=$(realpath -m "${2:-results/self-tuning}")
jointd=$(realpath "${JOINTD:-build/release/daemon/jointd}")
jobs=${JOBS:-2}
repo=$(pwd)
mkdir -p "$out/configs"

# shellcheck source=lib/lockstep_runs.sh
source scripts/lib/lockstep_runs.sh

# The default FAM's learning joints and the four rolls.
rolls_learning="l_hip_pitch, l_knee_pitch, l_ankle_pitch, r_hip_pitch, r_knee_pitch, r_ankle_pitch,
  l_hip_roll, r_hip_roll, l_ankle_roll, r_ankle_roll"

# A gait of section 6 (period s, sway deg, lift deg) learning off, with the default FAM, with its
# leak fading, with the fading leak learning the rolls too, and with the rolls' own FAM.
gait() {
  local period=$1 sway=$2 lift=$3
  local file motion
  file=$(stepping_gait "$period" "$sway" "$lift")
  motion="motion: {motions: {gait: {file: $file}}, run: gait}"
  local duration=$((2 + 60 * period))
  local name=gait-$period-$sway-$lift
  echo "$name-off $(config "$name-off" "include: $repo/config/experiments/walk-off.yaml
$motion") $duration"
  echo "$name-fam $(config "$name-fam" "include: $repo/config/experiments/walk-fam.yaml
$motion") $duration"
  echo "$name-fading $(config "$name-fading" "include: $repo/config/experiments/walk-fam-fading.yaml
$motion") $duration"
  echo "$name-fading-rolls $(config "$name-fading-rolls" "include: $repo/config/experiments/walk-fam-fading.yaml
$motion
joints: {groups: {learning: [$rolls_learning]}}") $duration"
  echo "$name-rolls-own $(config "$name-rolls-own" "include: $repo/config/experiments/walk-fam-fading-rolls.yaml
$motion") $duration"
}

plan() {
  if [[ $what == fading || $what == all ]]; then
    for name in crouch-off crouch-fam crouch-fam-noleak crouch-fam-fading crouch-fam-fading-rolls \
      load-off load-fam load-fam-fading; do
      echo "$name $repo/config/experiments/$name.yaml 154"
    done
    stepping_gaits | while read -r period sway lift; do gait "$period" "$sway" "$lift"; done
  fi
  if [[ $what == slowdown || $what == all ]]; then
    echo "crouch-off-long $repo/config/experiments/crouch-off.yaml 482"
    echo "paper-supervised-long $repo/config/experiments/crouch-fam-paper-supervised.yaml 482"
    echo "paper-slowed-long $repo/config/experiments/crouch-fam-paper-slowed.yaml 482"
    echo "paper-slowed-all-long $repo/config/experiments/crouch-fam-paper-slowed-all.yaml 482"
    for motion in crouch load walk; do
      local duration=154
      [[ $motion == walk ]] && duration=116
      for learner in fam ilc; do
        local base=$motion-$learner
        [[ $learner == ilc ]] && base=ilc-$motion
        echo "$motion-$learner $repo/config/experiments/$base.yaml $duration"
        local variant
        for variant in "unslowed max_slowdown: 0" "rise slow_on_rise: true" \
          "shrink slow_on_shrink: true"; do
          local name=$motion-$learner-${variant%% *}
          echo "$name $(config "$name" "include: $repo/config/experiments/$base.yaml
supervisor: {${variant#* }}") $duration"
        done
      done
    done
  fi
}

export -f run
export out jointd LOG_LEVEL
plan | xargs -P "$jobs" -L 1 bash -c 'run "$@"' _
python3 scripts/self_tuning_table.py "$out"

#!/usr/bin/env bash
# The runs behind docs/results.md's measured actuator delay (section 14): lockstep jointd runs into
# RESULTS (default results/delay/), one report per run, then scripts/delay_table.py prints their
# tables.
#
#   scripts/delay-experiments.sh [sweep|joints|auto|gaits|all] [RESULTS]
#
# sweep: the crouch (19 cycles) with the simulated bus's delay set to 0, 1, 2, 4 and 6 ticks each
# way (hal.sim.can), and at each the default FAM without its leak with the actuator queue swept
# over QUEUES (default 0 2 4 ... 16 20 24: the one learner whose figures the queue moves, section
# 3), the default FAM and the ILC over FLAT_QUEUES (default 0 12 24: the sweeps of sections 4 and
# 10 are flat), each also on `auto`.
# joints: the crouch with the bus at JOINT_BUS ticks each way (default 2, the shipped), the
# default FAM without its leak with one pair's queue (both hips, both knees or both ankles: JOINTS,
# default all three) swept over JOINT_QUEUES (default 0 4 8 ... 32) and the others' at 12: each
# joint's own best queue, against its measured delay.
# auto: the crouch, the 5 kg load and stepping in place (19 cycles each) with the default FAM and
# the ILC, hand-set (12 ticks) against `auto`, on the shipped bus (2 ticks each way).
# gaits: the eight stepping gaits of section 6 (60 cycles each: stepping's cycle RMS scatters by
# about 30 %, so its steady state is cycles 40-59), the same learners hand-set against `auto`.
# JOBS (default 2) runs at a time, each at nice 5. JOINTD (default build/release/daemon/jointd).
set -euo pipefail
cd "$(dirname "$0")/.."
what=${1:-all}
out=$(realpath -m "${2:-results/delay}")
jointd=$(realpath "${JOINTD:-build/release/daemon/jointd}")
jobs=${JOBS:-2}
queues=${QUEUES:-0 2 4 6 8 10 12 14 16 20 24}
flat_queues=${FLAT_QUEUES:-0 12 24}
joint_queues=${JOINT_QUEUES:-0 4 8 12 16 20 24 28 32}
joint_bus=${JOINT_BUS:-2}
joint_kinds=${JOINTS:-hip knee ankle}
repo=$(pwd)
mkdir -p "$out/configs"

# shellcheck source=lib/lockstep_runs.sh
source scripts/lib/lockstep_runs.sh

# The learner's delay setting in YAML: FAM's actuator queue or ILC's lead.
delay_yaml() {  # learner, value
  case $1 in
    ilc) echo "joints: {settings: {learning: {ilc: {lead_ticks: $2}}}}" ;;
    *) echo "joints: {settings: {learning: {fam: {actuator_delay_ticks: $2}}}}" ;;
  esac
}

base_config() {  # learner of the sweep, motion
  case $1-$2 in
    fam-crouch) echo crouch-fam ;;
    fam-noleak-crouch) echo crouch-fam-noleak ;;
    ilc-*) echo "ilc-$2" ;;
    fam-*) echo "$2-fam" ;;
  esac
}

plan() {
  if [[ $what == sweep || $what == all ]]; then
    for bus in 0 1 2 4 6; do
      for learner in fam-noleak fam ilc; do
        local swept=$queues
        [[ $learner != fam-noleak ]] && swept=$flat_queues
        for queue in $swept auto; do
          local name=sweep-bus$bus-$learner-q$queue
          echo "$name $(config "$name" "include: $repo/config/experiments/$(base_config "$learner" crouch).yaml
hal: {sim: {can: {sensor_delay_ticks: $bus, command_latency_ticks: $bus}}}
$(delay_yaml "$learner" "$queue")") 154"
        done
      done
    done
  fi
  if [[ $what == joints || $what == all ]]; then
    local bus_yaml="hal: {sim: {can: {sensor_delay_ticks: $joint_bus, command_latency_ticks: $joint_bus}}}"
    for joint in $joint_kinds; do
      for queue in $joint_queues; do
        local name=joint-bus$joint_bus-$joint-q$queue
        # Joint keys after the groups' (layers apply in file order).
        echo "$name $(config "$name" "include: $repo/config/experiments/crouch-fam-noleak.yaml
$bus_yaml
joints: {settings: {l_${joint}_pitch: {fam: {actuator_delay_ticks: $queue}}, r_${joint}_pitch: {fam: {actuator_delay_ticks: $queue}}}}") 154"
      done
    done
    echo "joint-bus$joint_bus-all-qauto $(config "joint-bus$joint_bus-all-qauto" "include: $repo/config/experiments/crouch-fam-noleak.yaml
$bus_yaml
$(delay_yaml fam auto)") 154"
  fi
  if [[ $what == auto || $what == all ]]; then
    for motion in crouch load walk; do
      local duration=154
      [[ $motion == walk ]] && duration=116
      for learner in off fam ilc; do
        if [[ $learner == off ]]; then
          echo "auto-$motion-off $repo/config/experiments/$motion-off.yaml $duration"
          continue
        fi
        for queue in 12 auto; do
          local name=auto-$motion-$learner-q$queue
          echo "$name $(config "$name" "include: $repo/config/experiments/$(base_config "$learner" "$motion").yaml
$(delay_yaml "$learner" "$queue")") $duration"
        done
      done
    done
  fi
  if [[ $what == gaits || $what == all ]]; then
    stepping_gaits | while read -r period sway lift; do
      local file motion
      file=$(stepping_gait "$period" "$sway" "$lift")
      motion="motion: {motions: {gait: {file: $file}}, run: gait}"
      for learner in fam ilc; do
        for queue in 12 auto; do
          local name=gaits-$period-$sway-$lift-$learner-q$queue
          echo "$name $(config "$name" "include: $repo/config/experiments/$(base_config "$learner" walk).yaml
$motion
$(delay_yaml "$learner" "$queue")") $((2 + 60 * period))"
        done
      done
    done
  fi
}

export -f run
export out jointd LOG_LEVEL
plan | xargs -P "$jobs" -L 1 bash -c 'run "$@"' _
python3 scripts/delay_table.py "$out"

# The experiment scripts' runs (sourced): `out` is the results folder, `jointd` the binary. A run
# whose report exists is not run again, so an interrupted plan resumes where it stopped.
run() {  # name, config, duration (s)
  [[ -s "$out/$1.json" ]] && return 0
  nice -n 5 "$jointd" --config "$2" --lockstep --duration "$3" --log-level "${LOG_LEVEL:-warn}" \
    --report "$out/$1.json" >"$out/$1.log" 2>&1 || echo "run $1 failed (see $out/$1.log)" >&2
}

config() {  # name, YAML body; writes $out/configs/<name>.yaml, prints its path
  printf '%s\n' "$2" >"$out/configs/$1.yaml"
  echo "$out/configs/$1.yaml"
}

# The eight stepping gaits of docs/results.md's section 6, one "period sway lift" a line: periods
# 6 and 7 s, sways 5 and 6 deg (the rolls), lifts 4 and 6 deg (the knee; hip and ankle half).
stepping_gaits() {
  local period sway lift
  for period in 6 7; do
    for sway in 5 6; do
      for lift in 4 6; do echo "$period $sway $lift"; done
    done
  done
}

stepping_gait() {  # period, sway, lift; writes the motion file into $out/configs, prints its path
  local period=$1 sway=$2 lift=$3
  local half file=$out/configs/gait-$1-$2-$3.motion.yaml
  half=$(python3 -c "print($lift / 2)")
  cat >"$file" <<GAIT
period_s: $period
shape: two_harmonics
joints:
  l_hip_roll: {first_deg: $sway, shift: 0.5}
  r_hip_roll: {first_deg: $sway}
  l_ankle_roll: {first_deg: $sway}
  r_ankle_roll: {first_deg: $sway, shift: 0.5}
  r_hip_pitch: {rest_deg: 8, first_deg: $half}
  r_knee_pitch: {rest_deg: 16, first_deg: $lift}
  r_ankle_pitch: {rest_deg: 8, first_deg: $half}
  l_hip_pitch: {rest_deg: 8, first_deg: $half, shift: 0.5}
  l_knee_pitch: {rest_deg: 16, first_deg: $lift, shift: 0.5}
  l_ankle_pitch: {rest_deg: 8, first_deg: $half, shift: 0.5}
  l_shoulder_pitch: {rest_deg: 17}
  r_shoulder_pitch: {rest_deg: 17}
  l_elbow_pitch: {rest_deg: 73}
  r_elbow_pitch: {rest_deg: 73}
GAIT
  echo "$file"
}

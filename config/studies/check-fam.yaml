# Does the FAM study's best hold? config/fam-tuned.yaml beside config/fam-default.yaml at
# full length (19 cycles, steady state = the last 3) on the study's three motions and on two it
# never saw: the crouch at a 6 s period and stepping at a 5 s cycle. Each run is one trial of a
# grid over `motion`, its worst joint recorded against learning off.
name: check-fam
sampler: grid
parameters:
  motion: {}
motions:
  crouch-default: {config: check/crouch-fam-default.yaml, learning_off: ../experiments/crouch-off.yaml, duration_s: 154}
  crouch-tuned: {config: check/crouch-fam-tuned.yaml, learning_off: ../experiments/crouch-off.yaml, duration_s: 154}
  load-default: {config: check/load-fam-default.yaml, learning_off: ../experiments/load-off.yaml, duration_s: 154}
  load-tuned: {config: check/load-fam-tuned.yaml, learning_off: ../experiments/load-off.yaml, duration_s: 154}
  walk-default: {config: check/walk-fam-default.yaml, learning_off: ../experiments/walk-off.yaml, duration_s: 116}
  walk-tuned: {config: check/walk-fam-tuned.yaml, learning_off: ../experiments/walk-off.yaml, duration_s: 116}
  crouch6-default: {config: check/crouch6-fam-default.yaml, learning_off: check/crouch6-off.yaml, duration_s: 116}
  crouch6-tuned: {config: check/crouch6-fam-tuned.yaml, learning_off: check/crouch6-off.yaml, duration_s: 116}
  walk5-default: {config: check/walk5-fam-default.yaml, learning_off: check/walk5-off.yaml, duration_s: 97}
  walk5-tuned: {config: check/walk5-fam-tuned.yaml, learning_off: check/walk5-off.yaml, duration_s: 97}
objective:
  joints: [l_hip_pitch, l_knee_pitch, l_ankle_pitch, r_hip_pitch, r_knee_pitch, r_ankle_pitch]
  no_worse_than_off: true
run: {dir: "{motion}"}

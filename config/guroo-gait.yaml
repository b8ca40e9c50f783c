# Walking forward on the simulated GuRoo (config/motions/gait.yaml, docs/motions.md "Gait"), free
# standing, learning off: the crouch's robot and gains.
include: guroo-crouch.yaml

motion:
  motions:
    gait: {file: motions/gait.yaml}
  run: gait
  # The swing knee bends and straightens within a single support: twice the default's
  # acceleration (35 rad/s² against the joint's 0.16 kg·m² of rotor and the shank's inertia, about
  # 10 N·m).
  limits:
    l_knee_pitch: {acceleration_deg_s2: 3600}
    r_knee_pitch: {acceleration_deg_s2: 3600}

# The crouch's knee droops under the gravity torque (no integral action): on one leg that is the
# whole body's weight, so the walk takes the tuned knee of config/experiments/crouch-tuned-off.yaml.
joints:
  settings:
    knees: {position_gain: 15, pi: {kp: 10, ki: 30}}

# Experiment 7: the crouch with a well-tuned knee velocity loop (integral action, stiffer
# position loop), FAM off. Hip and ankle as in the baseline.
include: ../guroo-crouch.yaml
joints:
  settings:
    knees: {position_gain: 15, pi: {kp: 10, ki: 30}}

# Experiment 2 (coevolution): the default FAM on the knees only.
include: crouch-fam.yaml
joints:
  groups: {learning: [l_knee_pitch, r_knee_pitch]}

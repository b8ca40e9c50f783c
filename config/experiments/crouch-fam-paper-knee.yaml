# Experiment 2 (coevolution): the paper's FAM on the knees only.
include: crouch-fam-paper.yaml
joints:
  groups: {learning: [l_knee_pitch, r_knee_pitch]}

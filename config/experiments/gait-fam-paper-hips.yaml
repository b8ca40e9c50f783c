# Walking forward with the paper's FAM on the hip pitches only (docs/results.md, 13): it still
# topples the robot.
include: [../guroo-gait.yaml, ../fam-paper.yaml]
joints:
  groups:
    learning: [l_hip_pitch, r_hip_pitch]

# Walking forward with the crouch's default FAM on the hip pitches only (docs/results.md, 13): the
# hips carry the walk's largest error, and learning them keeps the stance foot flatter; the knees
# and ankles learning as well topple the robot.
include: [../guroo-gait.yaml, ../fam-default.yaml]
joints:
  groups:
    learning: [l_hip_pitch, r_hip_pitch]

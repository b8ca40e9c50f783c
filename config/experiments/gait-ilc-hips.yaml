# Walking forward with the ILC on the hip pitches only, at a third of the crouch's learning gain
# (docs/results.md, 13): at the crouch's 0.3 it topples the robot in stride 21.
include: [../guroo-gait.yaml, ../ilc-default.yaml]
joints:
  groups:
    learning: [l_hip_pitch, r_hip_pitch]
  settings:
    learning:
      ilc: {learning_gain: 0.1}

# A wave of the right hand, standing at the crouch's rest posture: the arm rises sideways to 75 deg
# of shoulder roll and back once a cycle, the forearm waving three times about the elbow's 73 deg
# on the way (25 deg each side at the top). A motion of the project's own, made as an example of
# the format (docs/motions.md): 16 keyframes, values to 0.001 deg.
period_s: 4
joints: [r_shoulder_roll, r_elbow_pitch]
hold_deg: {l_hip_pitch: 8, l_knee_pitch: 16, l_ankle_pitch: 8, r_hip_pitch: 8, r_knee_pitch: 16,
           r_ankle_pitch: 8, l_shoulder_pitch: 17, r_shoulder_pitch: 17, l_elbow_pitch: 73}
keyframes:
  - {phase: 0,      deg: [  0.000,  73.000]}
  - {phase: 0.0625, deg: [  2.855,  73.879]}
  - {phase: 0.125,  deg: [ 10.983,  75.589]}
  - {phase: 0.1875, deg: [ 23.149,  70.047]}
  - {phase: 0.25,   deg: [ 37.500,  60.500]}
  - {phase: 0.3125, deg: [ 51.851,  66.386]}
  - {phase: 0.375,  deg: [ 64.017,  88.089]}
  - {phase: 0.4375, deg: [ 72.145,  95.218]}
  - {phase: 0.5,    deg: [ 75.000,  73.000]}
  - {phase: 0.5625, deg: [ 72.145,  50.782]}
  - {phase: 0.625,  deg: [ 64.017,  57.911]}
  - {phase: 0.6875, deg: [ 51.851,  79.614]}
  - {phase: 0.75,   deg: [ 37.500,  85.500]}
  - {phase: 0.8125, deg: [ 23.149,  75.953]}
  - {phase: 0.875,  deg: [ 10.983,  70.411]}
  - {phase: 0.9375, deg: [  2.855,  72.121]}

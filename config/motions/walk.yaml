# Stepping in place (config/guroo-walk.yaml says how it was chosen): hip and ankle roll sway the
# pelvis over one foot while the other leg shortens by its hip, knee and ankle pitch, then the
# mirror image (a shift of half a cycle), from the crouch's rest posture. A shape rather than
# keyframes: evaluated by the expressions the gait was written in, it reproduces the walking
# experiments to the last digit (docs/motions.md, "Shapes").
period_s: 6
# deg = rest_deg + first_deg (sin 2 pi (phase + shift) - sin 2 pi shift)
#                + second_deg (sin 4 pi (phase + shift) - sin 4 pi shift)
shape: two_harmonics
joints:
  l_hip_roll: {first_deg: 5.5, shift: 0.5}  # adducts at 0.25: the pelvis moves left
  r_hip_roll: {first_deg: 5.5}              # abducts at 0.25
  l_ankle_roll: {first_deg: 5.5}            # keeps the feet flat on the floor
  r_ankle_roll: {first_deg: 5.5, shift: 0.5}
  r_hip_pitch: {rest_deg: 8, first_deg: 2.5}
  r_knee_pitch: {rest_deg: 16, first_deg: 5}
  r_ankle_pitch: {rest_deg: 8, first_deg: 2.5}
  l_hip_pitch: {rest_deg: 8, first_deg: 2.5, shift: 0.5}
  l_knee_pitch: {rest_deg: 16, first_deg: 5, shift: 0.5}
  l_ankle_pitch: {rest_deg: 8, first_deg: 2.5, shift: 0.5}
  l_shoulder_pitch: {rest_deg: 17}
  r_shoulder_pitch: {rest_deg: 17}
  l_elbow_pitch: {rest_deg: 73}
  r_elbow_pitch: {rest_deg: 73}

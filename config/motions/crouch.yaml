# The paper's crouch (section 4): hip 22, knee 35, ankle 16 degrees of pitch down from a slightly
# crouched rest and back, once a period, along (1 - cos 2 pi phase) / 2 — smooth, still at the
# rest posture; the arms held. A shape rather than keyframes: evaluated by the expressions the
# crouch was written in, it reproduces the paper's experiments to the last digit
# (docs/motions.md, "Shapes").
period_s: 8
shape: raised_cosine  # deg = rest_deg + amplitude_deg (1 - cos 2 pi phase) / 2
joints:
  l_hip_pitch: {rest_deg: 8, amplitude_deg: 22}
  l_knee_pitch: {rest_deg: 16, amplitude_deg: 35}
  l_ankle_pitch: {rest_deg: 8, amplitude_deg: 16}
  r_hip_pitch: {rest_deg: 8, amplitude_deg: 22}
  r_knee_pitch: {rest_deg: 16, amplitude_deg: 35}
  r_ankle_pitch: {rest_deg: 8, amplitude_deg: 16}
  l_shoulder_pitch: {rest_deg: 17}
  r_shoulder_pitch: {rest_deg: 17}
  l_elbow_pitch: {rest_deg: 73}
  r_elbow_pitch: {rest_deg: 73}

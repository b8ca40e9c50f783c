# The paper's crouch on the simulated GuRoo (section 4): hip 22, knee 35, ankle 16 degrees of pitch
# from a slightly crouched rest, 8 s a cycle. The PI gains are the baseline's; learning off.
# Experiments include this file and override what they vary (config/experiments/).
include: hal/guroo.yaml

daemon:
  rt_priority: 80
  lock_memory: true

motion:
  kind: crouch
  period_s: 8
  settle_s: 2
  rest_deg: {l_hip_pitch: 8, l_knee_pitch: 16, l_ankle_pitch: 8,
             r_hip_pitch: 8, r_knee_pitch: 16, r_ankle_pitch: 8,
             l_shoulder_pitch: 17, r_shoulder_pitch: 17, l_elbow_pitch: 73, r_elbow_pitch: 73}
  crouch:
    depth: 1.0
    amplitude_deg: {l_hip_pitch: 22, l_knee_pitch: 35, l_ankle_pitch: 16,
                    r_hip_pitch: 22, r_knee_pitch: 35, r_ankle_pitch: 16}

joints:
  defaults: {stack: [pi], position_gain: 22, pi: {kp: 12, ki: 200}}
  groups:
    servos: [l_shoulder_pitch, l_shoulder_roll, l_elbow_pitch,
             r_shoulder_pitch, r_shoulder_roll, r_elbow_pitch]
    knees: [l_knee_pitch, r_knee_pitch]
    hips: [l_hip_pitch, r_hip_pitch]
    ankles: [l_ankle_pitch, r_ankle_pitch]
  settings:
    servos: {stack: []}
    knees: {position_gain: 10, pi: {kp: 10, ki: 2}}
    hips: {position_gain: 10, pi: {kp: 6, ki: 20}}
    ankles: {position_gain: 30, pi: {kp: 16, ki: 0}}

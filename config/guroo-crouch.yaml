# The paper's crouch on the simulated GuRoo (section 4): hip 22, knee 35, ankle 16 degrees of pitch
# from a slightly crouched rest, 8 s a cycle. The PI gains are the baseline's, "poorly tuned" as in
# the paper (docs/results.md says how they were chosen); learning off. The project's FAM is
# config/fam-default.yaml; experiments include this file and override what they vary
# (config/experiments/).
include: hal/guroo.yaml

daemon:
  rt_priority: 80
  lock_memory: true

hal:
  sim:
    # Two 4 ms periods each way on the CAN bus (status frame in, voltage command out): the delays
    # the paper's activity queues exist for. The velocity loops below are stable with them.
    can: {sensor_delay_ticks: 2, command_latency_ticks: 2}

# The project's motions (config/motions/, docs/motions.md); the run starts the crouch.
motion:
  motions:
    crouch: {file: motions/crouch.yaml}
    walk: {file: motions/walk.yaml}
    wave: {file: motions/wave.yaml}
  run: crouch
  settle_s: 2

# v_sp = v_des + position_gain (q_des + c - q), V = kp (v_sp - v) + ki ∫(v_sp - v)  (V per rad/s).
joints:
  # Yaw, roll and spine: loaded only when the body sways (the walking gait); kp 12 rings with the
  # 4-period bus delay once they carry weight, and the robot falls.
  defaults: {stack: [pi], position_gain: 15, pi: {kp: 8, ki: 50}}
  groups:
    servos: [l_shoulder_pitch, l_shoulder_roll, l_elbow_pitch,
             r_shoulder_pitch, r_shoulder_roll, r_elbow_pitch]
    knees: [l_knee_pitch, r_knee_pitch]
    hips: [l_hip_pitch, r_hip_pitch]
    ankles: [l_ankle_pitch, r_ankle_pitch]
  settings:
    servos: {stack: []}
    # The poorly tuned knee: a proportional velocity loop without integral action, so the crouch's
    # gravity torque shows as velocity droop and hence as position error (2-4 deg RMS, the paper's
    # 2.85). A tuned knee is in config/experiments/crouch-tuned-off.yaml.
    knees: {position_gain: 10, pi: {kp: 8, ki: 0}}
    hips: {position_gain: 10, pi: {kp: 6, ki: 20}}
    # Proportional only like the knee, but lightly loaded and stiffly held; kp 16 rings with the
    # bus delay and topples the robot in the first cycle.
    ankles: {position_gain: 30, pi: {kp: 12, ki: 0}}

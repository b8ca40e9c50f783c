# GuRoo's HAL: six motor boards on CAN, 21 joints. Boards 0-4 each drive three DC motors (0, 1: left
# leg; 2, 3: right leg; 4: spine); board 5 is a servo board driving the six arm servos on channels
# 0-5. Every backend reads `backend`, `period_s`, `boards` and `joints`; each reads its own section.
# DC-motor commands are volts (|v| <= command_limit, the supply); servo commands are position
# targets in rad. Ranges are rad, inside the model's joint limits. Positive angles flex, abduct or
# turn outwards, on both sides (the right side's roll and yaw axes are mirrored).
hal:
  backend: sim
  period_s: 0.004
  boards: 6
  # The robot's model, named once: the simulator builds it, the balance estimate places the feet's
  # load cells through its chains, the live view draws it.
  urdf: ../guroo.urdf
  joints:
    - {name: l_hip_yaw, board: 0, channel: 0, actuator: dc_motor, command_limit: 48.0, range: [-0.8, 0.8]}
    - {name: l_hip_roll, board: 0, channel: 1, actuator: dc_motor, command_limit: 48.0, range: [-0.4, 0.6]}
    - {name: l_hip_pitch, board: 0, channel: 2, actuator: dc_motor, command_limit: 48.0, range: [-0.6, 1.6]}
    - {name: l_knee_pitch, board: 1, channel: 0, actuator: dc_motor, command_limit: 48.0, range: [0.0, 2.2]}
    - {name: l_ankle_pitch, board: 1, channel: 1, actuator: dc_motor, command_limit: 48.0, range: [-0.8, 0.9]}
    - {name: l_ankle_roll, board: 1, channel: 2, actuator: dc_motor, command_limit: 48.0, range: [-0.5, 0.5]}
    - {name: r_hip_yaw, board: 2, channel: 0, actuator: dc_motor, command_limit: 48.0, range: [-0.8, 0.8]}
    - {name: r_hip_roll, board: 2, channel: 1, actuator: dc_motor, command_limit: 48.0, range: [-0.4, 0.6]}
    - {name: r_hip_pitch, board: 2, channel: 2, actuator: dc_motor, command_limit: 48.0, range: [-0.6, 1.6]}
    - {name: r_knee_pitch, board: 3, channel: 0, actuator: dc_motor, command_limit: 48.0, range: [0.0, 2.2]}
    - {name: r_ankle_pitch, board: 3, channel: 1, actuator: dc_motor, command_limit: 48.0, range: [-0.8, 0.9]}
    - {name: r_ankle_roll, board: 3, channel: 2, actuator: dc_motor, command_limit: 48.0, range: [-0.5, 0.5]}
    - {name: spine_yaw, board: 4, channel: 0, actuator: dc_motor, command_limit: 48.0, range: [-0.8, 0.8]}
    - {name: spine_pitch, board: 4, channel: 1, actuator: dc_motor, command_limit: 48.0, range: [-0.4, 0.8]}
    - {name: spine_roll, board: 4, channel: 2, actuator: dc_motor, command_limit: 48.0, range: [-0.4, 0.4]}
    - {name: l_shoulder_pitch, board: 5, channel: 0, actuator: servo, command_limit: 2.5, range: [-1.0, 2.5]}
    - {name: l_shoulder_roll, board: 5, channel: 1, actuator: servo, command_limit: 2.5, range: [-0.2, 1.6]}
    - {name: l_elbow_pitch, board: 5, channel: 2, actuator: servo, command_limit: 2.5, range: [0.0, 2.2]}
    - {name: r_shoulder_pitch, board: 5, channel: 3, actuator: servo, command_limit: 2.5, range: [-1.0, 2.5]}
    - {name: r_shoulder_roll, board: 5, channel: 4, actuator: servo, command_limit: 2.5, range: [-0.2, 1.6]}
    - {name: r_elbow_pitch, board: 5, channel: 5, actuator: servo, command_limit: 2.5, range: [0.0, 2.2]}

  # The `sim` backend: the robot of hal.urdf in Simbody. Sources and assumptions of every figure
  # below: docs/guroo-model.md.
  sim:
    substeps: 2            # linearly implicit Euler steps per period (2 ms each)
    gravity: 9.81          # m/s², along -z
    fixed_base: false      # true pins the pelvis, level, at base_height (m) above the floor
    seed: 1                # of the frame-loss draws
    # Where it starts (rad; unlisted joints 0): slightly crouched, arms hanging, elbows just off
    # their stops. A free robot starts with its left foot level and its lowest sphere on the floor.
    initial_posture:
      l_hip_pitch: 0.14
      l_knee_pitch: 0.28
      l_ankle_pitch: 0.14
      r_hip_pitch: 0.14
      r_knee_pitch: 0.28
      r_ankle_pitch: 0.14
      l_elbow_pitch: 0.1
      r_elbow_pitch: 0.1
    motor:                   # every dc_motor joint: Maxon RE32-class, 156:1 planetary gearhead
      supply_voltage: 48.0   # V
      torque_constant: 0.0445  # N·m/A = V·s/rad: 10 N·m at 2 A through 156:1 at 72 %
      resistance: 1.45       # Ω: motor constant 0.037 N·m/√W, like the RE32 family
      gear_ratio: 156
      gear_efficiency: 0.72
      rotor_inertia: 6.4e-6  # kg·m² (64 g·cm²): 0.156 kg·m² at the joint
      current_limit: 6.0     # A, the board's driver: 30 N·m at the joint
      viscous_friction: 0.05  # N·m·s/rad at the joint
      coulomb_friction: 0.3   # N·m at the joint
      coulomb_velocity: 0.02  # rad/s, smoothing of the Coulomb term
    servo:                   # every servo joint: a large digital servo with its own position loop
      stiffness: 30.0        # N·m/rad
      damping: 0.5           # N·m·s/rad
      torque_limit: 6.0      # N·m
      reflected_inertia: 0.01  # kg·m²
      torque_per_amp: 1.5    # N·m/A, for the current reading
    joint_stop: {stiffness: 2000.0, damping: 20.0}  # past the model's joint limits
    contact:                 # four 1 cm spheres per foot on the floor
      floor_height: 0.0      # m
      stiffness: 5.0e7       # Pa, effective Hertz modulus: 0.35 mm sinkage per sphere standing
      dissipation: 2.0       # s/m, Hunt–Crossley
      static_friction: 0.9
      dynamic_friction: 0.8
      transition_velocity: 0.01  # m/s
    sensors:
      encoder_lines: 500     # per motor revolution; x4 quadrature x156 = 20 µrad per count
      velocity_filter: 0.5   # v += 0.5 (count difference / period - v), each period
      current_resolution: 0.01  # A
      servo_resolution: 0.005   # rad, the servo board's potentiometer reading
      # σ of Gaussian noise on each encoder position reading, on top of the counts (seeded; the
      # velocity estimate stays the counts'). 0: the readings are the quantised counts exactly.
      encoder_noise_deg: 0
    # The feet's load cells, a cell per contact sphere reading its normal force: left out, an
    # ideal sensor (docs/configuration.md, hal.sim.foot_sensors), e.g. a noisy, delayed one:
    #   foot_sensors: {noise_n: 0.5, offset_n: 0.0, saturation_n: 1000.0, delay_ticks: 1}
    can:
      sensor_delay_ticks: 1      # status frames arrive one period late
      command_latency_ticks: 1   # commands act one period after they are written
      frame_loss_probability: 0.0
      stale_limit_ticks: 5       # a board's joints read invalid after 5 lost status frames
    # Scenario events (s from the start), e.g. the paper's load experiment (5 kg carried in both
    # hands, 0.2 m down the forearms) and disturbances:
    #   - {at: 40.0, type: payload, mass: 5.0, links: [l_forearm, r_forearm], point: [0, 0, -0.2]}
    #   - {at: 10.0, type: push, link: pelvis, force: [40.0, 0.0, 0.0], duration: 0.1}
    #   - {at: 20.0, type: friction, static: 0.5, dynamic: 0.4}
    events: []

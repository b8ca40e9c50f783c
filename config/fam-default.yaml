# The project's default FAM: learning feed-forward on the hip, knee and ankle pitch joints of both
# legs, with the learning supervisor as its divergence guard. Include it after a motion config
# (include: [guroo-crouch.yaml, fam-default.yaml]). Chosen from the experiments of docs/results.md,
# which also gives the reasons; the plugin's own defaults are the paper's (docs/fam.md).
joints:
  groups:
    # The joints that learn; an experiment narrows it (knee-only FAM) by redefining the group.
    learning: [l_hip_pitch, l_knee_pitch, l_ankle_pitch, r_hip_pitch, r_knee_pitch, r_ankle_pitch]
  settings:
    learning:
      stack: [fam, pi]
      fam:
        phase_sets: 36          # the paper's
        # Two error sets: the correction is a(phase) + b(phase) * error. With the paper's 64 the
        # table is split by the very error it removes, each cell learns only while the error
        # passes through it, and after 19 cycles the knee is at 1.6 deg instead of 0.51 deg
        # (4 and 8 sets: 0.48 and 0.44 in the crouch; untried in the other motions).
        error_sets: 2
        error_range: 0.1        # rad: beyond the crouch's largest knee error (4.7 deg, FAM off)
        # Gain per motion cycle, whatever the period: at 0.5 the knee's error first falls by a third
        # a cycle.
        # The paper's 0.2 per 50 Hz update is about 4.4 per cycle here and topples the robot.
        alpha: 0.5
        alpha_mode: per_cycle
        update_rule: weighted
        sensor_delay_ticks: 0   # the bus's 8 ms is under one 20 ms trajectory tick
        actuator_delay_ticks: 12  # the paper's 0.24 s; the paper's FAM topples the robot without it
        # Forgetting per update, 5-7 % a cycle. Stepping repeats only roughly, and without it the
        # table wanders: after 35-50 step cycles the ankle error grows past FAM off's (at 0.002
        # still on two of four gaits tried over 60 cycles). The price: the crouch's knee settles
        # at 0.51 deg instead of 0.02 deg.
        leak: 0.003
        max_correction: 0.1     # rad: 1.9 times the largest correction learned (knee, 3.05 deg)

supervisor:
  enabled: true
  warmup_cycles: 1
  rise_fraction: 0.05
  rises_to_roll_back: 2
  rollbacks_to_freeze: 3
  # A cycle's rise below 0.05 deg is noise. Roll-backs that a change of plant (the load, a coupled
  # joint's learning) explains are told apart by the trial cycle after each (docs/results.md, 9).
  rms_floor_deg: 0.05
  max_error_deg: 10
  max_tilt_deg: 15
  # The slow-down: a balance hold sends every learner to 1/16 of its rate, three calm cycles give
  # back each halving. It never acts on this learner on the crouch, the load or stepping (the guard
  # never holds it); the paper's FAM learns under it without a fall (docs/results.md, 11). A rise
  # or a shrink short of a hold do not slow (slow_on_rise, slow_on_shrink): they would here.
  max_slowdown: 4
  restore_cycles: 3

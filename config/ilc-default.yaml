# The project's ILC (plugins/ilc/, docs/ilc.md): band-limited, phase-indexed learning feed-forward on
# the hip, knee and ankle pitch joints of both legs, under the learning supervisor. Include it after
# a motion config (include: [guroo-crouch.yaml, ilc-default.yaml]); the FAM counterpart is
# fam-default.yaml. Chosen from the runs of docs/results.md ("Beyond the paper: ILC"), which give
# the reasons.
joints:
  groups:
    learning: [l_hip_pitch, l_knee_pitch, l_ankle_pitch, r_hip_pitch, r_knee_pitch, r_ankle_pitch]
  settings:
    learning:
      stack: [ilc, pi]
      ilc:
        nodes: 72
        harmonics: 2
        learning_gain: 0.3
        lead_ticks: 12
        sensor_delay_ticks: 0
        max_correction: 0.2
        rate_limit: 0.02

supervisor:
  enabled: true
  warmup_cycles: 1
  rise_fraction: 0.05
  rises_to_roll_back: 2
  rollbacks_to_freeze: 3
  rms_floor_deg: 0.05
  max_error_deg: 10
  max_tilt_deg: 15
  # The slow-down: a balance hold sends every learner to 1/16 of its rate, three calm cycles give
  # back each halving. It never acts on this learner on the crouch, the load or stepping (the guard
  # never holds it); a diverging ILC (learning gain 4) held once learns on under it instead of
  # being held for good (docs/results.md, 11). A rise or a shrink short of a hold do not slow
  # (slow_on_rise, slow_on_shrink): they would here.
  max_slowdown: 4
  restore_cycles: 3

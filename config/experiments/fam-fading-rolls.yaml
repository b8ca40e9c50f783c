# The four roll joints learning too, for config/experiments/*-fam-fading-rolls.yaml: a fading-leak
# FAM of their own beside the pitch joints' (docs/results.md, 6). Stepping's rolls carry the
# body's weight from foot to foot, and the pitch joints' learning, which lifts the feet as the gait
# asks, adds what the foot's lift and landing do to them (harmonics 3-9 of the cycle); the pitch
# joints' FAM on the rolls as well (alpha 0.5, 2 error sets over +-0.1 rad) leaves three of the
# eight gaits above learning off and topples a fourth. Half the rate, and 4 error sets over
# +-0.05 rad: the error axis's inner sets sit at +-0.95 deg, where the rolls' errors are, so
# their error-following part (a per-phase gain) answers the landing's transient.
joints:
  groups:
    rolls: [l_hip_roll, r_hip_roll, l_ankle_roll, r_ankle_roll]
  settings:
    rolls:
      stack: [fam, pi]
      fam:
        phase_sets: 36
        error_sets: 4
        error_range: 0.05
        alpha: 0.25
        alpha_mode: per_cycle
        update_rule: weighted
        sensor_delay_ticks: 0
        actuator_delay_ticks: 12
        leak: 0.003
        leak_repeat_ratio: 4
        max_correction: 0.1

# The paper's FAM literally (section 4): 36 phase x 64 error sets, alpha 0.2 at every 50 Hz update
# on every cell with non-zero membership, a 12-tick (0.24 s) actuator queue, on the joints of
# fam-default.yaml; no supervisor, which the paper did not have. Experiments 1-3, 6 and 8.
include: fam-default.yaml
joints:
  settings:
    learning:
      fam: {phase_sets: 36, error_sets: 64, error_range: 0.1, alpha: 0.2, alpha_mode: per_update,
            update_rule: every_active, sensor_delay_ticks: 0, actuator_delay_ticks: 12, leak: 0,
            max_correction: 0.2}
supervisor: {enabled: false}

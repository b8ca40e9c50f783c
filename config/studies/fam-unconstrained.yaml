# The FAM study (fam.yaml) without its constraint: does the search beat the hand-picked
# config/fam-default.yaml on the objective alone? (docs/tuning.md (a))
name: fam-unconstrained
trials: 200
seed: 1
sampler: tpe
group: learning
parameters:
  fam.alpha: {range: [0.01, 3.0], log: true}
  fam.alpha_mode: {}
  fam.error_sets: {range: [2, 64], log: true}
  fam.error_range: {range: [0.01, 0.3], log: true}
  fam.leak: {range: [0.0, 0.02]}
  fam.actuator_delay_ticks: {range: [0, 24]}
  fam.max_correction: {range: [0.02, 0.3], log: true}
enqueue:  # config/fam-default.yaml
  - {fam.alpha: 0.5, fam.alpha_mode: per_cycle, fam.error_sets: 2, fam.error_range: 0.1,
     fam.leak: 0.003, fam.actuator_delay_ticks: 12, fam.max_correction: 0.1}
motions:  # stepping first: where learning disturbs the joints it does not drive (the roll joints)
  stepping: {config: ../experiments/walk-fam.yaml, learning_off: ../experiments/walk-off.yaml,
             duration_s: 62}
  crouch: {config: ../experiments/crouch-fam.yaml, learning_off: ../experiments/crouch-off.yaml,
           duration_s: 82}
  load: {config: ../experiments/load-fam.yaml, learning_off: ../experiments/load-off.yaml,
         duration_s: 82}
objective:
  joints: [l_hip_pitch, l_knee_pitch, l_ankle_pitch, r_hip_pitch, r_knee_pitch, r_ankle_pitch]
  reduce: rms
  no_worse_than_off: false
  tolerance_deg: 0.01
pruning: {startup_trials: 20}
slurm: {tasks: 2}

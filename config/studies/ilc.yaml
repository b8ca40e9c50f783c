# The ILC study of docs/tuning.md (b): the ILC's gain, harmonics, nodes, lead and rate limit on the
# six pitch joints, scored on the crouch, the 5 kg load and walking (the hard case) together,
# against config/ilc-default.yaml (the first trial). 10-cycle runs, as the FAM study.
name: ilc
trials: 200
seed: 2
sampler: tpe
group: learning
parameters:
  ilc.learning_gain: {range: [0.02, 1.0], log: true}
  ilc.harmonics: {range: [0, 8]}
  ilc.nodes: {range: [17, 360], log: true}
  ilc.lead_ticks: {range: [0, 30]}
  ilc.rate_limit: {range: [0.005, 0.2], log: true}
enqueue:  # config/ilc-default.yaml
  - {ilc.learning_gain: 0.3, ilc.harmonics: 2, ilc.nodes: 72, ilc.lead_ticks: 12,
     ilc.rate_limit: 0.02}
motions:
  crouch: {config: ../experiments/ilc-crouch.yaml, learning_off: ../experiments/crouch-off.yaml,
           duration_s: 82}
  load: {config: ../experiments/ilc-load.yaml, learning_off: ../experiments/load-off.yaml,
         duration_s: 82}
  walk: {config: ../experiments/ilc-walk.yaml, learning_off: ../experiments/walk-off.yaml,
         duration_s: 62}
objective:
  joints: [l_hip_pitch, l_knee_pitch, l_ankle_pitch, r_hip_pitch, r_knee_pitch, r_ankle_pitch]
  reduce: rms
  no_worse_than_off: true
  tolerance_deg: 0.01
pruning: {startup_trials: 20}
slurm: {tasks: 2}

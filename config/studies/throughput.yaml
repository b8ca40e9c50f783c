# The throughput measurement of docs/tuning.md (c): 30 trials of the FAM's alpha and leak on a
# 10-cycle crouch, no pruning, no baseline; the same spec with 1 and 2 local workers and through a
# 2-task Slurm array (STUDY=config/studies/throughput.yaml TRIALS=30 scripts/slurm-test.sh).
name: throughput
trials: 30
seed: 7
sampler: tpe
parameters:
  fam.alpha: {range: [0.05, 2.0], log: true}
  fam.leak: {range: [0.0, 0.01]}
motions:
  crouch: {config: ../experiments/crouch-fam.yaml, duration_s: 82}
objective:
  joints: [l_knee_pitch, r_knee_pitch]
pruning: {enabled: false}

# The study scripts/slurm-test.sh runs through a single-node Slurm: 8 trials of the FAM's alpha and
# leak on a 3-cycle crouch, in 2 array tasks on one storage (the journal file, then PostgreSQL).
name: slurm-ci
trials: 8
seed: 5
sampler: tpe
parameters:
  fam.alpha: {range: [0.05, 2.0], log: true}
  fam.leak: {range: [0.0, 0.01]}
motions:
  crouch: {config: ../../config/experiments/crouch-fam.yaml,
           learning_off: ../../config/experiments/crouch-off.yaml, duration_s: 26}
objective:
  joints: [l_knee_pitch, r_knee_pitch]
  no_worse_than_off: true
slurm: {tasks: 2}
# A task cancelled mid-trial (scripts/slurm-test.sh does it) is dead after 10 s without heartbeat.
heartbeat: {interval_s: 2, grace_s: 10}

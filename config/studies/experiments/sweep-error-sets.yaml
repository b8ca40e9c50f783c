# An experiments sweep (scripts/experiments.sh): crouch-fam with the learning joints' fam.error_sets at each
# value, into RESULTS/sweep-error-sets/<value>/ with telemetry at 10 Hz.
name: sweep-error-sets
sampler: grid
parameters:
  fam.error_sets: {values: [2, 4, 8, 16, 32, 64, 128]}
motions:
  crouch: {config: ../../experiments/crouch-fam.yaml, duration_s: 154}
objective: {joints: [l_knee_pitch]}
run: {dir: "sweep-error-sets/{fam.error_sets}", telemetry: true, telemetry_rate_hz: 10}

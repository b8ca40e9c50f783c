# An experiments sweep (scripts/experiments.sh): crouch-fam with the learning joints' fam.phase_sets at each
# value, into RESULTS/sweep-phase-sets/<value>/ with telemetry at 10 Hz.
name: sweep-phase-sets
sampler: grid
parameters:
  fam.phase_sets: {values: [9, 18, 36, 72]}
motions:
  crouch: {config: ../../experiments/crouch-fam.yaml, duration_s: 154}
objective: {joints: [l_knee_pitch]}
run: {dir: "sweep-phase-sets/{fam.phase_sets}", telemetry: true, telemetry_rate_hz: 10}

# An experiments sweep (scripts/experiments.sh): crouch-fam with the learning joints' fam.alpha at each
# value, into RESULTS/sweep-alpha/<value>/ with telemetry at 10 Hz.
name: sweep-alpha
sampler: grid
parameters:
  fam.alpha: {values: [0.05, 0.1, 0.2, 0.5, 1, 2]}
motions:
  crouch: {config: ../../experiments/crouch-fam.yaml, duration_s: 154}
objective: {joints: [l_knee_pitch]}
run: {dir: "sweep-alpha/{fam.alpha}", telemetry: true, telemetry_rate_hz: 10}

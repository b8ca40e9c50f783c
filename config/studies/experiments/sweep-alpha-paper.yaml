# An experiments sweep (scripts/experiments.sh): crouch-fam-paper with the learning joints' fam.alpha at each
# value, into RESULTS/sweep-alpha-paper/<value>/ with telemetry at 10 Hz.
name: sweep-alpha-paper
sampler: grid
parameters:
  fam.alpha: {values: [0.01, 0.02, 0.05, 0.1, 0.2, 0.5]}
motions:
  crouch: {config: ../../experiments/crouch-fam-paper.yaml, duration_s: 154}
objective: {joints: [l_knee_pitch]}
run: {dir: "sweep-alpha-paper/{fam.alpha}", telemetry: true, telemetry_rate_hz: 10}

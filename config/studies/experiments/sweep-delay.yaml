# An experiments sweep (scripts/experiments.sh): crouch-fam with the learning joints' fam.actuator_delay_ticks at each
# value, into RESULTS/sweep-delay/<value>/ with telemetry at 10 Hz.
name: sweep-delay
sampler: grid
parameters:
  fam.actuator_delay_ticks: {values: [0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20]}
motions:
  crouch: {config: ../../experiments/crouch-fam.yaml, duration_s: 154}
objective: {joints: [l_knee_pitch]}
run: {dir: "sweep-delay/{fam.actuator_delay_ticks}", telemetry: true, telemetry_rate_hz: 10}

# An experiments sweep (scripts/experiments.sh): crouch-fam-paper-slow with the learning joints' fam.actuator_delay_ticks at each
# value, into RESULTS/sweep-delay-paper/<value>/ with telemetry at 10 Hz.
name: sweep-delay-paper
sampler: grid
parameters:
  fam.actuator_delay_ticks: {values: [0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20]}
motions:
  crouch: {config: ../../experiments/crouch-fam-paper-slow.yaml, duration_s: 154}
objective: {joints: [l_knee_pitch]}
run: {dir: "sweep-delay-paper/{fam.actuator_delay_ticks}", telemetry: true, telemetry_rate_hz: 10}

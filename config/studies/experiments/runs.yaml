# The experiments' single runs (scripts/experiments.sh): each motion one trial of a grid over
# `motion`, run as its config stands into RESULTS/<name>/ with full-rate telemetry. Every run
# lasts the 2 s settle plus 19 cycles (8 s crouch, 6 s walk), the three long walks 60.
name: runs
sampler: grid
parameters:
  motion: {}
motions:
  # the long runs first, so that they do not finish last and alone
  walk-fam-long: {config: ../../experiments/walk-fam.yaml, duration_s: 362}
  walk-fam-long-noleak: {config: ../../experiments/walk-fam-noleak.yaml, duration_s: 362}
  walk-off-long: {config: ../../experiments/walk-off.yaml, duration_s: 362}
  crouch-off: {config: ../../experiments/crouch-off.yaml, duration_s: 154}
  crouch-fam: {config: ../../experiments/crouch-fam.yaml, duration_s: 154}
  crouch-fam-paper: {config: ../../experiments/crouch-fam-paper.yaml, duration_s: 154}
  crouch-fam-knee: {config: ../../experiments/crouch-fam-knee.yaml, duration_s: 154}
  crouch-fam-paper-knee: {config: ../../experiments/crouch-fam-paper-knee.yaml, duration_s: 154}
  crouch-fam-noqueue: {config: ../../experiments/crouch-fam-noqueue.yaml, duration_s: 154}
  crouch-fam-paper-noqueue: {config: ../../experiments/crouch-fam-paper-noqueue.yaml, duration_s: 154}
  load-off: {config: ../../experiments/load-off.yaml, duration_s: 154}
  load-fam: {config: ../../experiments/load-fam.yaml, duration_s: 154}
  crouch-tuned-off: {config: ../../experiments/crouch-tuned-off.yaml, duration_s: 154}
  crouch-tuned-fam: {config: ../../experiments/crouch-tuned-fam.yaml, duration_s: 154}
  crouch-fam-fast: {config: ../../experiments/crouch-fam-fast.yaml, duration_s: 154}
  crouch-fam-fast-noguard: {config: ../../experiments/crouch-fam-fast-noguard.yaml, duration_s: 154}
  crouch-fam-floor05: {config: ../../experiments/crouch-fam-floor05.yaml, duration_s: 154}
  load-fam-floor05: {config: ../../experiments/load-fam-floor05.yaml, duration_s: 154}
  crouch-fam-paper-supervised: {config: ../../experiments/crouch-fam-paper-supervised.yaml, duration_s: 154}
  crouch-fam-noleak: {config: ../../experiments/crouch-fam-noleak.yaml, duration_s: 154}
  crouch-fam-noleak-noqueue: {config: ../../experiments/crouch-fam-noleak-noqueue.yaml, duration_s: 154}
  walk-off: {config: ../../experiments/walk-off.yaml, duration_s: 116}
  walk-fam: {config: ../../experiments/walk-fam.yaml, duration_s: 116}
  walk-fam-paper: {config: ../../experiments/walk-fam-paper.yaml, duration_s: 116}
  # the balance table (docs/results.md, 11)
  crouch-fam-paper-supervised-long: {config: ../../experiments/crouch-fam-paper-supervised.yaml, duration_s: 482}
  ilc-crouch: {config: ../../experiments/ilc-crouch.yaml, duration_s: 154}
  ilc-load: {config: ../../experiments/ilc-load.yaml, duration_s: 154}
  ilc-walk: {config: ../../experiments/ilc-walk.yaml, duration_s: 116}
  load-fam-paper: {config: ../../experiments/load-fam-paper.yaml, duration_s: 154}
  load-fam-paper-noqueue: {config: ../../experiments/load-fam-paper-noqueue.yaml, duration_s: 154}
  walk-fam-paper-noqueue: {config: ../../experiments/walk-fam-paper-noqueue.yaml, duration_s: 116}
  # walking forward (docs/results.md, 13): 60 strides after the lead-in, for figures 12 and 13
  gait-off: {config: ../../experiments/gait-off.yaml, duration_s: 90}
  gait-fam: {config: ../../experiments/gait-fam.yaml, duration_s: 90}
  gait-ilc: {config: ../../experiments/gait-ilc.yaml, duration_s: 90}
objective: {joints: [l_knee_pitch]}
run: {dir: "{motion}", telemetry: true}

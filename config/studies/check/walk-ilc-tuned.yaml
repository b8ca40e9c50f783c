include: [../../experiments/walk-off.yaml, ../../ilc-tuned.yaml]

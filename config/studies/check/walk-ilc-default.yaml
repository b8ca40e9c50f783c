include: [../../experiments/walk-off.yaml, ../../ilc-default.yaml]

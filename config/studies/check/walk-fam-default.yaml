include: [../../experiments/walk-off.yaml, ../../fam-default.yaml]

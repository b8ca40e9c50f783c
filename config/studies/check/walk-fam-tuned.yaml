include: [../../experiments/walk-off.yaml, ../../fam-tuned.yaml]

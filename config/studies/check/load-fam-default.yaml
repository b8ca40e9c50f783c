include: [../../experiments/load-off.yaml, ../../fam-default.yaml]

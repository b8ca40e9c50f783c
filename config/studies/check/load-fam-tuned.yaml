include: [../../experiments/load-off.yaml, ../../fam-tuned.yaml]

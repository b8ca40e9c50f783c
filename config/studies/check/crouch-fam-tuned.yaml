include: [../../experiments/crouch-off.yaml, ../../fam-tuned.yaml]

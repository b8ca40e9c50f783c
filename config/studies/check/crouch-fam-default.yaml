include: [../../experiments/crouch-off.yaml, ../../fam-default.yaml]

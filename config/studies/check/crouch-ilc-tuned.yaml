include: [../../experiments/crouch-off.yaml, ../../ilc-tuned.yaml]

include: [../../experiments/crouch-off.yaml, ../../ilc-default.yaml]

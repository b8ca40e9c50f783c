include: [../../experiments/load-off.yaml, ../../ilc-default.yaml]

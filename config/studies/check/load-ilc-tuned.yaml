include: [../../experiments/load-off.yaml, ../../ilc-tuned.yaml]

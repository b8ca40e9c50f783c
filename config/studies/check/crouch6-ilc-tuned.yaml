include: [crouch6-off.yaml, ../../ilc-tuned.yaml]

include: [crouch6-off.yaml, ../../ilc-default.yaml]

include: [crouch6-off.yaml, ../../fam-default.yaml]

include: [crouch6-off.yaml, ../../fam-tuned.yaml]

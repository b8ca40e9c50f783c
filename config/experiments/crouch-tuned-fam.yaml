# Experiment 7: the well-tuned knee with the default FAM.
include: [crouch-tuned-off.yaml, ../fam-default.yaml]

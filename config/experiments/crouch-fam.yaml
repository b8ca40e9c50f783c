# Experiments 1 and 7: the crouch with the project's default FAM on hip, knee and ankle pitch.
include: [../guroo-crouch.yaml, ../fam-default.yaml]

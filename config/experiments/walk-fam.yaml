# Experiment 6: stepping in place with the crouch's default FAM, unchanged.
include: [../guroo-walk.yaml, ../fam-default.yaml]

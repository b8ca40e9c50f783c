# Walking forward with the crouch's default FAM, unchanged.
include: [../guroo-gait.yaml, ../fam-default.yaml]

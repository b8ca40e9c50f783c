# The crouch with FAM on both knees (weighted rule, alpha 0.05): the daemon test's learning case.
include: ../../../config/guroo-crouch.yaml
joints:
  settings:
    knees: {stack: [fam, pi], fam: {alpha: 0.05, update_rule: weighted}}

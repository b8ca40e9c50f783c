# Experiments 1 and 7: the crouch with the poorly tuned PI alone (FAM off), the baseline.
include: ../guroo-crouch.yaml

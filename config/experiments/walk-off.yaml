# Experiment 6: stepping in place (../guroo-walk.yaml), FAM off.
include: ../guroo-walk.yaml

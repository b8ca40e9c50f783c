# Experiment 6: stepping in place with the paper's FAM.
include: [../guroo-walk.yaml, ../fam-paper.yaml]

# Experiment 1: the crouch with the paper's FAM (../fam-paper.yaml) on hip, knee and ankle pitch.
include: [../guroo-crouch.yaml, ../fam-paper.yaml]

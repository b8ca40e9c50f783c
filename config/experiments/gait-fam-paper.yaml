# Walking forward with the paper's FAM.
include: [../guroo-gait.yaml, ../fam-paper.yaml]

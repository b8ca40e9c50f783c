# The 5 kg load at 42 s (load-off.yaml) with the paper's FAM (../fam-paper.yaml): its balance
# beside learning off, the default FAM and the ILC (docs/results.md, 11).
include: [load-off.yaml, ../fam-paper.yaml]

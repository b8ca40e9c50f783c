# Experiment 5: the load of load-off.yaml with the default FAM, after five cycles of learning.
include: [load-off.yaml, ../fam-default.yaml]

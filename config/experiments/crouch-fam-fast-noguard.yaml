# Experiment 9 (divergence guard): crouch-fam-fast.yaml with the supervisor off.
include: crouch-fam-fast.yaml
supervisor: {enabled: false}

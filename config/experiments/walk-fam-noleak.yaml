# Experiment 6, long: stepping in place with the default FAM but no forgetting (leak 0), the
# reason for the default's leak: run for 60 cycles by scripts/experiments.sh.
include: walk-fam.yaml
joints: {settings: {learning: {fam: {leak: 0}}}}

# Experiment 9 (divergence guard): the default FAM at alpha 3 per cycle, past the stable range,
# supervisor on.
include: crouch-fam.yaml
joints: {settings: {learning: {fam: {alpha: 3.0}}}}

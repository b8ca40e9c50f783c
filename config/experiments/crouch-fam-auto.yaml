# The default FAM of crouch-fam.yaml with its actuator queue measured on line instead of the paper's
# 12 ticks (docs/fam.md, docs/results.md 14): per joint, in the settle and the warm-up cycle.
include: crouch-fam.yaml
joints: {settings: {learning: {fam: {actuator_delay_ticks: auto}}}}

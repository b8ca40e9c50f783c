# The default FAM of walk-fam.yaml with its actuator queue measured on line instead of the paper's
# 12 ticks (docs/fam.md, docs/results.md 14): per joint, the loop's answer to the learned
# correction once a cycle identifies it, 12 until then.
include: walk-fam.yaml
joints: {settings: {learning: {fam: {actuator_delay_ticks: auto}}}}

# The default FAM of walk-fam.yaml with its leak fading as the motion repeats: scaled by the
# error's cycle-to-cycle scatter over its level, divided by leak_repeat_ratio (docs/fam.md).
include: walk-fam.yaml
joints: {settings: {learning: {fam: {leak_repeat_ratio: 4}}}}

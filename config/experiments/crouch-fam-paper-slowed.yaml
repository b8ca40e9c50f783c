# The paper's FAM under the supervisor (crouch-fam-paper-supervised.yaml) with the slow-down: a
# rise or a shrinking balance margin halves a joint's learning rate before any roll-back or hold, a
# balance hold sends it to the slowest (1/16), three calm cycles give back one halving
# (docs/results.md, 11).
include: crouch-fam-paper-supervised.yaml
supervisor: {max_slowdown: 4, restore_cycles: 3}

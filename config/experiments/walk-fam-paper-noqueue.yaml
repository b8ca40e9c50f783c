# Stepping in place with the paper's FAM without its actuator activity queue (docs/results.md, 11).
include: walk-fam-paper.yaml
joints: {settings: {learning: {fam: {actuator_delay_ticks: 0}}}}

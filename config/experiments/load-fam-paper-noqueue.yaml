# load-fam-paper.yaml without the actuator activity queue (docs/results.md, 11).
include: load-fam-paper.yaml
joints: {settings: {learning: {fam: {actuator_delay_ticks: 0}}}}

# Experiment 3: the paper's FAM without the actuator activity queue.
include: crouch-fam-paper.yaml
joints: {settings: {learning: {fam: {actuator_delay_ticks: 0}}}}

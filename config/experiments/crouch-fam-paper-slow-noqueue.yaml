# Experiment 3: crouch-fam-paper-slow.yaml without the actuator activity queue.
include: crouch-fam-paper-slow.yaml
joints: {settings: {learning: {fam: {actuator_delay_ticks: 0}}}}

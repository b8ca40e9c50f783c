# Experiment 3: the default FAM without the actuator activity queue (errors credited to the
# current input).
include: crouch-fam.yaml
joints: {settings: {learning: {fam: {actuator_delay_ticks: 0}}}}

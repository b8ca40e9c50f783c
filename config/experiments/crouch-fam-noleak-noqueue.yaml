# crouch-fam-noleak.yaml without the actuator activity queue.
include: crouch-fam-noleak.yaml
joints: {settings: {learning: {fam: {actuator_delay_ticks: 0}}}}

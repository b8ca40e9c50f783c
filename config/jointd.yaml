# jointd's main configuration: the paper's crouch on the GuRoo with FAM learning feed-forward on
# the knees. The hardware is the Simbody simulation (hal/guroo.yaml: backend sim); a robot's
# installation sets hal.backend to its CAN boards. Learned tables persist in daemon.state_dir.
include: guroo-crouch.yaml

joints:
  settings:
    knees: {stack: [fam, pi], fam: {alpha: 0.05, update_rule: weighted}}

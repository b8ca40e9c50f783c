# jointd's main configuration: the paper's crouch on the GuRoo with the project's default FAM on
# the hip, knee and ankle pitch joints (config/fam-default.yaml, chosen in docs/results.md). The
# hardware is the Simbody simulation (hal/guroo.yaml: backend sim); a robot's installation sets
# hal.backend to its CAN boards. Learned tables persist in daemon.state_dir.
include: [guroo-crouch.yaml, fam-default.yaml]

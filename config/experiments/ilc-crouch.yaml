# Beyond the paper: the crouch with the project's ILC (../ilc-default.yaml) on hip, knee and ankle
# pitch; scripts/ilc-experiments.sh.
include: [../guroo-crouch.yaml, ../ilc-default.yaml]

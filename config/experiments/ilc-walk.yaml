# Beyond the paper: stepping in place (../guroo-walk.yaml) with the crouch's ILC, unchanged.
include: [../guroo-walk.yaml, ../ilc-default.yaml]

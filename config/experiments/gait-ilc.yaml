# Walking forward with the crouch's ILC, unchanged.
include: [../guroo-gait.yaml, ../ilc-default.yaml]

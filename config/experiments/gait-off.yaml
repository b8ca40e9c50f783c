# Walking forward (../guroo-gait.yaml: ZMP preview gait, the stabiliser on), learning off.
include: ../guroo-gait.yaml

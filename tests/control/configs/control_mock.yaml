# The daemon tests' three mock joints with what the control socket's tests need on top: a group,
# a tighter command limit on the hip, and a FAM that learns from the first cycle on.
include: ../../daemon/configs/mock_crouch.yaml
joints:
  groups: {legs: [knee, hip]}
  settings:
    hip: {pi: {output_limit: 12}}
supervisor: {warmup_cycles: 0}

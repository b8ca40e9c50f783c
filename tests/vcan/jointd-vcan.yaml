# jointd's crouch (config/jointd.yaml: the crouch with the default FAM) on the socketcan backend,
# vcan0 in the qemu guest of scripts/vcan-test.sh, against the can_board_sim process (mock plant).
# Paths are those of the source tree, which the guest mirrors under /jointd.
include: [../../config/guroo-crouch.yaml, ../../config/fam-default.yaml]

daemon:
  rt_priority: 80
  lock_memory: true

hal:
  backend: socketcan
  socketcan:
    interface: vcan0
    # An emulated machine (TCG) is slow and its clock jumps: the whole period for the replies,
    # and a lost board after three missed deadlines in a row, not one.
    reply_timeout_s: 0.004
    stale_limit_ticks: 3

# The scenarios judge faults of a running crouch: it starts at once here (the robot's default on
# this backend is on_request, waiting for `jointctl arm` and `jointctl motion start`: the
# waits_for_operator scenario's jointd-vcan-operator.yaml).
motion:
  start: auto

# The vcan crouch (motion.start auto) with a state directory, whose running marker a kill -9
# leaves behind, so the next start waits for the operator on the control socket whatever
# motion.start says (faults.sh's unclean_restart).
include: [jointd-vcan.yaml]

daemon:
  state_dir: /tmp/jointd-vcan-state
  control:
    socket: /tmp/jointd-vcan.sock

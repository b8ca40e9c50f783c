# The vcan crouch with the robot's default start (motion.start on_request): jointd comes up
# disarmed and waits for `jointctl arm`, then `jointctl motion start` (faults.sh's
# waits_for_operator) on its control socket.
include: [jointd-vcan.yaml]

daemon:
  control:
    socket: /tmp/jointd-vcan.sock

motion:
  start: on_request

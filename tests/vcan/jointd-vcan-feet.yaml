# The vcan crouch with GuRoo's two foot sensor boards (docs/can-protocol.md, "Foot forces"): board 0
# (frames 0x300) under the left foot, board 1 (0x301) under the right, four cells each at the
# corners of the sole (config/guroo.urdf's contact spheres); the control socket for jointctl stats
# (faults.sh's foot_silence, whose boards' process reads the same declaration).
include: [jointd-vcan.yaml]

daemon:
  control:
    socket: /tmp/jointd-vcan.sock

hal:
  socketcan:
    feet:
      - name: l_foot
        board: 0
        cells: [[0.11, 0.04, -0.07], [0.11, -0.04, -0.07], [-0.05, 0.04, -0.07], [-0.05, -0.04, -0.07]]
      - name: r_foot
        board: 1
        cells: [[0.11, 0.04, -0.07], [0.11, -0.04, -0.07], [-0.05, 0.04, -0.07], [-0.05, -0.04, -0.07]]

# The paper's crouch on the simulated GuRoo (config/guroo-crouch.yaml) with the Foxglove live view
# on this machine's loopback (its 3D panel shows hal.urdf's model): docs/live-view.md.
include: guroo-crouch.yaml
daemon:
  foxglove: {listen: 127.0.0.1:8765}

# The walk on the simulated GuRoo (config/guroo-gait.yaml) with the live view's robot model, so a
# recording has its transforms, its URDF and the balance scene.
include: ../../../config/guroo-gait.yaml
daemon:
  foxglove: {urdf: ../../../config/guroo.urdf}

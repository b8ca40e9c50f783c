# The walk on the simulated GuRoo (config/guroo-gait.yaml), whose hal.urdf gives the live view its
# robot model, so a recording has its transforms, its URDF and the balance scene.
include: ../../../config/guroo-gait.yaml

# The paper's crouch on the simulated GuRoo (8 s a cycle after 2 s of settling), whose hal.urdf
# gives the live view its robot model, so a recording has its transforms and URDF.
include: ../../../config/guroo-crouch.yaml

# The GuRoo's 21 joints and the crouch with FAM on the six pitch joints, on the physics-free mock
# backend: what the daemon itself costs per tick.
include: ../../config/guroo-crouch.yaml
hal:
  backend: mock
joints:
  settings:
    knees: {stack: [fam, pi]}
    hips: {stack: [fam, pi]}
    ankles: {stack: [fam, pi]}

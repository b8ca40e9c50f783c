# The paper's crouch of config/guroo-crouch.yaml, PI alone, with MuJoCo moving the GuRoo.
include: [../../../config/guroo-crouch.yaml, ../../../config/hal/mujoco.yaml]

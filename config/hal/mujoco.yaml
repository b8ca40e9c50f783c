# The same GuRoo on MuJoCo instead of Simbody (docs/guroo-model.md, "Two engines"): the `hal.sim`
# section of whatever config includes this one stays as it is — model, laws, boards, sensors,
# events — and only the engine changes. Include it after the config it switches, e.g.
#   include: [guroo-crouch.yaml, hal/mujoco.yaml]
# or run every experiment on it: ENGINE=mujoco scripts/experiments.sh (docs/reproducing.md).
hal:
  backend: mujoco

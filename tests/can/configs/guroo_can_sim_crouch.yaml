# The paper's crouch of config/guroo-crouch.yaml with the same Simbody GuRoo, but every command
# and every reading goes through the board protocol: the daemon's CanHost, the codec and the
# simulated boards (can_sim). The CAN exchange itself delays each reading by one period, so the
# plant's own modelled sensor delay is one period less than in the direct run.
include: ../../../config/guroo-crouch.yaml

hal:
  backend: can_sim
  can_sim: {inner: sim}
  sim:
    can: {sensor_delay_ticks: 0}

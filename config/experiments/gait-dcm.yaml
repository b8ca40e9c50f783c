# Walking forward (../guroo-gait.yaml), learning off, the stabiliser's divergent component of
# motion term on (docs/balance.md, "The gait's stabiliser"): the pelvis's shift follows the
# measured CoM's DCM error against the plan's as well as the ZMP's. Opt-in: it walks the 60
# strides and survives invisible changes of its gains longer than the ZMP term alone, but its
# stance margin is 0 mm in every stride as before and the learners still fall (results.md, 13).
include: ../guroo-gait.yaml
balance:
  stabiliser: {dcm_gain: 4, velocity_cutoff_hz: 2, max_shift_mm: 50}

# The default FAM with the 0.5 deg floor fam-default.yaml needed before the supervisor judged its
# roll-backs by a trial cycle: what the 0.05 deg floor gains (docs/results.md, 9).
include: crouch-fam.yaml
supervisor: {rms_floor_deg: 0.5}

# The supervisor's own default floor (0.05 deg) under the default FAM: what fam-default.yaml's
# rms_floor_deg of 0.5 avoids.
include: crouch-fam.yaml
supervisor: {rms_floor_deg: 0.05}

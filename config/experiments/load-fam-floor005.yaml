# The 5 kg load with the supervisor's own default floor (0.05 deg): see crouch-fam-floor005.yaml.
include: load-fam.yaml
supervisor: {rms_floor_deg: 0.05}

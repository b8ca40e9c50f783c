# The 5 kg load with the 0.5 deg floor: see crouch-fam-floor05.yaml.
include: load-fam.yaml
supervisor: {rms_floor_deg: 0.5}

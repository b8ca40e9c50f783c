# Beyond the paper: the crouch with encoder noise of σ = 0.01 deg on every DC joint's reading.
include: ilc-crouch.yaml
hal: {sim: {sensors: {encoder_noise_deg: 0.01}}}

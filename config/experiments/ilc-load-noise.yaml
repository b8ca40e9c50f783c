# Beyond the paper: the 5 kg load with encoder noise of σ = 0.01 deg, with the ILC.
include: ilc-load.yaml
hal: {sim: {sensors: {encoder_noise_deg: 0.01}}}

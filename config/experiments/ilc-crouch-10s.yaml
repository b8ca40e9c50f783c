# Beyond the paper: the crouch at a 10 s period, the ILC not retuned.
include: ilc-crouch.yaml
motion: {motions: {crouch: {period_s: 10}}}

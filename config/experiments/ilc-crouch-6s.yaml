# Beyond the paper: the crouch at a 6 s period, the ILC not retuned (lead and gain as at 8 s).
include: ilc-crouch.yaml
motion: {motions: {crouch: {period_s: 6}}}

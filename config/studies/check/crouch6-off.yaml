# Unseen by the studies: the crouch at a 6 s period (config/experiments/ilc-crouch-6s.yaml style).
include: ../../experiments/crouch-off.yaml
motion: {motions: {crouch: {period_s: 6}}}

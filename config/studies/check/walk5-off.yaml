# Unseen by the studies: stepping at a 5 s cycle instead of 6 s.
include: ../../experiments/walk-off.yaml
motion: {motions: {walk: {period_s: 5}}}

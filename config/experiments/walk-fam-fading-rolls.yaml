# Stepping with the fading-leak FAM of walk-fam-fading.yaml on the pitch joints and the rolls'
# own (fam-fading-rolls.yaml): every leg joint of seven of the eight gaits of docs/results.md's
# section 6 below learning off over 60 cycles.
include: [walk-fam-fading.yaml, fam-fading-rolls.yaml]

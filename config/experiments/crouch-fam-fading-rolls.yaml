# The crouch with the fading-leak FAM of crouch-fam-fading.yaml and the rolls learning too
# (fam-fading-rolls.yaml): the rolls hardly move in the crouch, and the knee keeps its 0.056 deg.
include: [crouch-fam-fading.yaml, fam-fading-rolls.yaml]

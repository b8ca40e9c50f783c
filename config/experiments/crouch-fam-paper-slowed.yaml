# The paper's FAM (crouch-fam-paper.yaml) under the project's learning supervisor as
# ../fam-default.yaml sets it, the slow-down included: a balance hold sends every learner to 1/16 of
# its rate, three calm cycles give back each halving (docs/results.md, 11).
include: crouch-fam-paper.yaml
supervisor: {enabled: true}

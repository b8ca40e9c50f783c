# The paper's FAM (crouch-fam-paper.yaml) under the project's learning supervisor, which the paper
# did not have: how long it keeps the robot standing (docs/results.md, 9).
include: crouch-fam-paper.yaml
supervisor: {enabled: true, rms_floor_deg: 0.05}

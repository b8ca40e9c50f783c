# The paper's FAM (crouch-fam-paper.yaml) under the project's learning supervisor, which the paper
# did not have, without its slow-down (as it was before it): how long it keeps the robot standing
# (docs/results.md, 9 and 11). crouch-fam-paper-slowed.yaml is the supervisor as the project uses it.
include: crouch-fam-paper.yaml
supervisor: {enabled: true, rms_floor_deg: 0.05, max_slowdown: 0}

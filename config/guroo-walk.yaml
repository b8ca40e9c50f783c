# Stepping in place on the simulated GuRoo, free-standing (the pelvis is not supported), for the
# paper's walking test (figs 12, 13): the crouch's robot, gains and rest posture, a gait instead
# of the crouch. Slow and quasi-static, so that it stands without a balance controller:
# - phase 0.25: hip and ankle roll sway the pelvis over the left foot while the right leg shortens
#   (hip 2.5, knee 5, ankle 2.5 deg more flexion) and its foot lifts about 7 mm; the left leg
#   straightens by as much;
# - phase 0.75: the mirror image, weight on the right foot.
# Chosen from gaits of periods 4-8 s, sway 4-7 deg, knee lift 4-8 deg: every gait of periods
# 6-7 s, sway 5-6 deg and lift 4-6 deg stands through 19 cycles with FAM off and with the default
# FAM at alpha 0.2, 0.5 and 1.0 per cycle; a 7 deg sway topples it sideways, with FAM or without,
# and an 8 deg lift without FAM. docs/results.md, "Walking".
include: guroo-crouch.yaml

motion: {run: walk}   # config/motions/walk.yaml

# Experiments 3 and 4: the paper's FAM at alpha 0.1 per update, the largest of the paper-alpha
# sweep that stands (0.2 topples the robot); base of the paper-FAM delay sweep.
include: crouch-fam-paper.yaml
joints: {settings: {learning: {fam: {alpha: 0.1}}}}

# The default FAM without forgetting (leak 0): what the leak costs in the crouch and what the
# queue is worth without it.
include: crouch-fam.yaml
joints: {settings: {learning: {fam: {leak: 0}}}}

# The ILC of ilc-crouch.yaml with its lead measured on line instead of the paper's 12 ticks
# (docs/ilc.md, docs/results.md 14): per joint, the loop's answer to the learned correction once a
# cycle identifies it, 12 until then.
include: ilc-crouch.yaml
joints: {settings: {learning: {ilc: {lead_ticks: auto}}}}

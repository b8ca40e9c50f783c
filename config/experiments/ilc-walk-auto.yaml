# The ILC of ilc-walk.yaml with its lead measured on line instead of the paper's 12 ticks
# (docs/ilc.md, docs/results.md 14): per joint, in the settle and the warm-up cycle.
include: ilc-walk.yaml
joints: {settings: {learning: {ilc: {lead_ticks: auto}}}}

include: [walk5-off.yaml, ../../fam-default.yaml]

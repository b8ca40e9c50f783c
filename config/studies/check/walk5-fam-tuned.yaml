include: [walk5-off.yaml, ../../fam-tuned.yaml]

include: [walk5-off.yaml, ../../ilc-tuned.yaml]

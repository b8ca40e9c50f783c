include: [walk5-off.yaml, ../../ilc-default.yaml]

# Beyond the paper: the 5 kg load of load-off.yaml (at 42 s, after five cycles) with the ILC.
include: [load-off.yaml, ../ilc-default.yaml]

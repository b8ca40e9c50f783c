# Experiment 5: 5 kg in both hands (0.2 m down the forearms, arms forward as if carrying) at
# 42 s, 40 s into the motion: after five cycles. FAM off.
include: ../guroo-crouch.yaml
hal:
  sim:
    events:
      - {at: 42.0, type: payload, mass: 5.0, links: [l_forearm, r_forearm], point: [0, 0, -0.2]}

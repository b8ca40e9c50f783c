# mock_crouch.yaml's crouch: knee 10 -> 45 deg, hip 0 -> -22, elbow 0 -> 10 and back, 2 s a cycle,
# along (1 - cos 2 pi phase) / 2 at 8 keyframes.
period_s: 2
joints: [knee, hip, elbow]
keyframes:
  - {phase: 0, deg: [10, 0, 0]}
  - {phase: 0.125, deg: [15.1256313292354, -3.22182540694798, 1.46446609406726]}
  - {phase: 0.25, deg: [27.5, -11, 5]}
  - {phase: 0.375, deg: [39.8743686707646, -18.778174593052, 8.53553390593274]}
  - {phase: 0.5, deg: [45, -22, 10]}
  - {phase: 0.625, deg: [39.8743686707646, -18.778174593052, 8.53553390593274]}
  - {phase: 0.75, deg: [27.5, -11, 5]}
  - {phase: 0.875, deg: [15.1256313292354, -3.22182540694798, 1.46446609406726]}

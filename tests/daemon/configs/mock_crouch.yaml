# Three joints on the physics-free mock backend: enough to exercise the whole daemon in tests.
hal:
  backend: mock
  period_s: 0.004
  boards: 2
  joints:
    - {name: knee, board: 0, channel: 0, actuator: dc_motor, command_limit: 24, range: [-0.2, 1.5]}
    - {name: hip, board: 0, channel: 1, actuator: dc_motor, command_limit: 24, range: [-1.0, 1.0]}
    - {name: elbow, board: 1, channel: 0, actuator: servo, command_limit: 2.0, range: [-2, 2]}
motion:
  motions: {crouch: {file: mock_crouch_motion.yaml}}
  settle_s: 0.5
joints:
  defaults: {stack: [pi], position_gain: 10, pi: {kp: 20, ki: 100}}
  settings:
    elbow: {stack: []}
    knee: {stack: [fam, pi], fam: {alpha: 0.05, update_rule: weighted}}

# control_mock.yaml with a second motion in the library (the same crouch under another name), for
# the tests of a switch between motions.
include: control_mock.yaml
motion:
  motions: {again: {file: ../../daemon/configs/mock_crouch_motion.yaml}}
  run: crouch

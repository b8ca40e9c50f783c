# mock_crouch.yaml with the supervisor's slow-down and every trigger of it (docs/results.md, 11).
include: mock_crouch.yaml
supervisor: {max_slowdown: 4, slow_on_rise: true, slow_on_shrink: true}

# Bad-input fixture for tests/apps/scenario_test.cc: the flow list on line 5 is never closed.
name: syntax_error
seed: 3
agents:
  - {id: 1, path_m: [[1.0, 0.0], [2.0, 0.0]}
  - {id: 2, path_m: [[1.0, 1.0]]}

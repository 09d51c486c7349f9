# Bad-input fixture for tests/apps/scenario_test.cc: line 7 misspells agents[1].speed_mps.
name: unknown_nested_key
seed: 3
agents:
  - {id: 1, path_m: [[1.0, 0.0], [2.0, 0.0]], speed_mps: 1.0}
  - id: 2
    sped_mps: 1.2
    path_m: [[1.0, 1.0]]

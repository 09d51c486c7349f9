name: bad_speed
agents:
  - {id: 1, path_m: [[2, 0], [3, 0]], speed_mps: -1.0}

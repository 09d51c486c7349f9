name: bad_yaml
agents:
  - {id: 1, path_m: [[2, 0], [3, 0]
sensor: {model: kinect_v1

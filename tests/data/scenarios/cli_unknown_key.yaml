name: bad_unknown_key
seed: 1
sensor:
  model: kinect_v1
  hieght_m: 1.2

# Seed 000's Fig. 1: a group of three in an L — two walking side by side and one behind the
# nearer of them — coming towards the sensor, so the third person is partly hidden by the
# leading row. Exact paths keep the formation; the ground truth labels the three one group.
name: l_shaped_group
seed: 5
duration_s: 4.0
frame_rate_hz: 15

sensor:
  model: kinect_v1
  height_m: 1.2
  pitch_deg: -8.0

agents:
  - {id: 1, path_m: [[7.5, 0.35], [2.3, 0.35]], speed_mps: 1.2, height_m: 1.78}
  - {id: 2, path_m: [[7.5, -0.40], [2.3, -0.40]], speed_mps: 1.2, height_m: 1.66}
  - {id: 3, path_m: [[8.4, 0.40], [3.2, 0.40]], speed_mps: 1.2, height_m: 1.72}
  # Someone crossing behind the group, to be seen in its occlusion shadow.
  - {id: 4, path_m: [[10.0, 3.0], [10.0, -3.0]], speed_mps: 1.0, height_m: 1.70, end: bounce}

groups:
  - {id: 1, agents: [1, 2, 3]}

perception:
  methods: [euclidean_clusters]

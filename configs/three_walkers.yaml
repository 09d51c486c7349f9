# Three pedestrians walking in the open in front of the sensor (no occluders).
name: three_walkers
seed: 3
duration_s: 3.0
frame_rate_hz: 10
sensor:
  model: kinect_v1
  height_m: 1.2
  pitch_deg: -8.0
# Three lanes side by side, walking away from the sensor and back: nobody hides anybody.
agents:
  - {id: 1, path_m: [[2.6, -1.0], [5.0, -1.0]], speed_mps: 1.1, height_m: 1.78, end: bounce}
  - {id: 2, path_m: [[2.8, 0.0], [5.2, 0.0]], speed_mps: 1.1, height_m: 1.66, end: bounce}
  - {id: 3, path_m: [[2.6, 1.0], [5.0, 1.0]], speed_mps: 1.1, height_m: 1.84, end: bounce}
perception:
  methods: [euclidean_clusters]

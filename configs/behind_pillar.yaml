# Edge case: one person stands right behind a pillar, fully hidden from the sensor, while two
# others walk past in the open. The hidden one must never count as visible.
name: behind_pillar
seed: 4
duration_s: 3.0
frame_rate_hz: 10
scene:
  pillars:
    - {center_m: [2.5, 0.0], radius_m: 0.35}
sensor:
  model: kinect_v1
  height_m: 1.2
  pitch_deg: -8.0
agents:
  - {id: 1, path_m: [[4.5, 0.0]], height_m: 1.75}     # hidden
  - {id: 2, path_m: [[3.0, 1.2], [4.6, 1.2]], speed_mps: 0.8, height_m: 1.70}
  - {id: 3, path_m: [[3.5, -1.5], [3.5, -1.0]], speed_mps: 0.2, height_m: 1.80}
perception:
  methods: [euclidean_clusters]

# Fifty pedestrians criss-crossing the sensor's field of view: the frame-generation benchmark's
# scene and a density stress case.
name: crowd50
seed: 11
duration_s: 4.0
frame_rate_hz: 15
scene:
  hall:
    min_m: [-2.0, -8.0]
    max_m: [18.0, 8.0]
  pillars:
    - {center_m: [6.0, 1.5], radius_m: 0.3}
    - {center_m: [6.0, -1.5], radius_m: 0.3}
sensor:
  model: kinect_v1
  height_m: 1.2
  pitch_deg: -8.0
spawner:
  count: 50
  region_min_m: [1.5, -3.5]
  region_max_m: [9.0, 3.5]
perception:
  methods: [euclidean_clusters]

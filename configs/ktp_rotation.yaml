# Seed 002's KTP-like set (Hacinecioglu et al., Sec. IV-A, after Munaro & Menegatti's Kinect
# Tracking Precision dataset): a Kinect v1 at 640 x 480 and 30 Hz on a robot; the robot turns on the spot: a 0.15 m square loop, 90 degrees at each corner at 30 deg/s.
# The same people in every file of the set (ktp_still, ktp_translation, ktp_rotation, ktp_arc), one
# part after the other: one person back and forth, three on random ways, two side by side, one
# running, five gathering and walking away. Everyone walks upright, as in KTP. Schema:
# docs/scenario.md; the set: docs/head_detector.md.
name: ktp_rotation
seed: 2
duration_s: 48
frame_rate_hz: 30
scene:
  hall:
    min_m: [-1.0, -5.0]
    max_m: [12.0, 5.0]
    wall_height_m: 3.0
  pillars:
    - {center_m: [9.0, 3.0], radius_m: 0.3}
  obstacles:
    - {min_m: [10.5, -3.5], max_m: [11.5, -1.5], height_m: 0.9}   # a desk at the back
sensor:
  model: kinect_v1
  height_m: 1.1
  pitch_deg: -5.0
robot:
  position_m: [0.0, 0.0]
  motion: route
  route_m: [[0.15, 0.0], [0.15, 0.15], [0.0, 0.15]]
  at_end: loop
  speed_mps: 0.1
  turn_rate_dps: 30
agents:
  # 1. One person back and forth (0-11 s), then out of view to the right.
  - {id: 1, path_m: [[2.0, 0.5], [7.0, 0.5], [2.2, 0.5], [2.2, -4.5]], speed_mps: 1.1}
  # 2. Three people on random ways (11-25 s), each coming in from a side.
  - {id: 2, path_m: [[3.0, -4.5], [4.0, -1.0], [6.0, 1.5], [3.5, 2.5], [3.0, 4.5]], speed_mps: 1.2, start_time_s: 11}
  - {id: 3, path_m: [[5.0, 4.5], [5.0, 0.8], [7.5, -1.2], [5.0, -4.5]], speed_mps: 1.0, start_time_s: 11.5}
  - {id: 4, path_m: [[5.0, -4.5], [7.0, -0.5], [3.5, -0.2], [2.5, -4.5]], speed_mps: 1.3, start_time_s: 12}
  # 3. Two people side by side on a straight line across the view (25-33 s).
  - {id: 5, path_m: [[4.0, -4.5], [4.0, 4.5]], speed_mps: 1.2, start_time_s: 25}
  - {id: 6, path_m: [[4.6, -4.5], [4.6, 4.5]], speed_mps: 1.2, start_time_s: 25}
  # 4. One person running across (33-36 s).
  - {id: 7, path_m: [[6.0, 4.5], [6.0, -4.5]], speed_mps: 3.0, pose: running, start_time_s: 33}
  # 5. Five people gather in front of the sensor and walk away together (36-48 s), then leave the
  # view. Everyone waits and ends out of view (the Kinect's 57 degrees), nearer than 6 m.
  - {id: 8, path_m: [[2.6, -4.5], [3.6, -0.35], [7.6, -0.35], [7.6, -4.5]], speed_mps: 1.2, start_time_s: 36}
  - {id: 9, path_m: [[2.6, 4.5], [3.6, 0.35], [7.6, 0.35], [7.6, 4.5]], speed_mps: 1.2, start_time_s: 36}
  - {id: 10, path_m: [[5.0, -4.5], [4.3, -0.7], [8.3, -0.7], [8.3, -4.5]], speed_mps: 1.2, start_time_s: 36.5}
  - {id: 11, path_m: [[5.5, 4.5], [4.3, 0.0], [7.0, 0.0], [7.0, 4.5]], speed_mps: 1.3, start_time_s: 35.5}
  - {id: 12, path_m: [[5.0, 4.5], [4.3, 0.7], [8.3, 0.7], [8.3, 4.5]], speed_mps: 1.2, start_time_s: 36.5}
perception:
  methods: [head_vfh_svm, pcl_people, euclidean_clusters]
  head_vfh_svm: {model_path: models/head_vfh_svm.yml}   # bash scripts/train_models.sh runs/train_models head_vfh_svm
  pcl_people: {model_path: models/pcl_people_hog.yaml}  # bash scripts/train_models.sh runs/train_models pcl_people

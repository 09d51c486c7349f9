# CrowdBench default scenario: eight people crossing a hall in front of a Kinect v1 at 1.2 m,
# two of them passing behind a pillar. `crowdbench run` with no file runs exactly this text.
# Schema: docs/scenario.md
name: default
seed: 7
duration_s: 4.0          # simulated time
frame_rate_hz: 15        # sensor frames per second

scene:
  hall:
    min_m: [-2.0, -8.0]  # corner of the hall with the smallest x, y
    max_m: [18.0, 8.0]
    wall_height_m: 3.0
    shadows: false
  pillars:
    - {center_m: [4.0, 0.8], radius_m: 0.3}

robot:                   # carries the sensor; people walk around it (docs/robot.md)
  position_m: [0.0, 0.0] # footprint centre, world frame
  heading_deg: 0.0       # 0 faces +x
  footprint: {shape: disc, radius_m: 0.25}
  motion: static         # static | route | guide | follow

sensor:
  model: kinect_v1       # kinect_v1 | kinect_v2 | ideal
  height_m: 1.2
  yaw_deg: 0.0           # on the robot: 0 looks along its heading
  pitch_deg: -8.0        # negative looks down
  fovy_deg: 45.6
  kinect_v1:             # every effect on/off with its parameters: docs/sensor.md
    range: {min_m: 0.5, max_m: 10.0}   # max_m: the driver's clipping
    axial_noise: true      # Nguyen et al. 2012, with the angle term
    lateral_noise: true
    quantisation: true     # disparity in 1/8 px, baseline 7.5 cm
    projector_shadow: true # from a second depth render at the IR projector
    edge: {enabled: true, radius_px: 1, jump_ratio: 0.05}
    grazing: {enabled: true, limit_deg: 8}
    dark_material: {enabled: true, min_return: 0.001, speckle_grains: 8}
    dropout: {enabled: true, probability: 0.002, hair_probability: 0.20}  # isolated holes
  color: {noise: true, motion_blur: false}

agents:
  - {id: 1, path_m: [[2.5, -2.0], [2.5, 2.0]], speed_mps: 1.0, height_m: 1.80}
  - {id: 2, path_m: [[3.5, 2.2], [3.5, -2.2]], speed_mps: 1.2, height_m: 1.65}
  - {id: 3, path_m: [[5.0, -2.5], [5.0, 2.5]], speed_mps: 1.4, height_m: 1.75, end: bounce}
  - {id: 4, path_m: [[1.8, 1.2], [4.8, 1.2]], speed_mps: 0.9, height_m: 1.70}
  - {id: 5, path_m: [[4.2, -1.6], [2.0, -0.4]], speed_mps: 1.1, height_m: 1.85}
  - {id: 6, path_m: [[4.6, 2.4], [4.6, -2.4]], speed_mps: 1.3, height_m: 1.60, start_time_s: 0.5}
  - {id: 7, path_m: [[3.0, 0.0]], height_m: 1.72}     # standing
  - {id: 8, path_m: [[5.5, 0.3], [2.8, 2.0], [5.5, 2.0]], speed_mps: 1.2, height_m: 1.78}

perception:
  methods: [euclidean_clusters]
  euclidean_clusters:
    voxel_m: 0.03
    cluster_tolerance_m: 0.06

scoring:
  match_radius_m: 0.5
  min_visibility: 0.25
  min_visible_px: 150

outputs:
  save_frames: false

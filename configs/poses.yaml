# Seed 002's own-poses set (Hacinecioglu et al., Sec. IV: "different people wandering around in
# arbitrary poses", a Kinect v2 kept stationary in a cluttered indoor scene): every pose of
# docs/poses.md, alone and in contact with others, among benches, a chair, a table, crates and a
# pillar. Schema: docs/scenario.md; the set: docs/head_detector.md.
name: poses
seed: 3
duration_s: 20
frame_rate_hz: 30
scene:
  hall:
    min_m: [-1.0, -5.0]
    max_m: [10.0, 5.0]
    wall_height_m: 3.0
  pillars:
    - {center_m: [4.5, -2.5], radius_m: 0.25}
  obstacles:
    - {min_m: [3.6, 1.0], max_m: [4.05, 2.4], height_m: 0.45}    # a bench
    - {min_m: [2.3, -2.3], max_m: [2.75, -1.85], height_m: 0.45} # a chair
    - {min_m: [5.0, -0.8], max_m: [5.8, 0.2], height_m: 0.75}    # a table
    - {min_m: [6.5, 1.5], max_m: [7.1, 2.1], height_m: 1.0}      # crates
sensor:
  model: kinect_v2
  height_m: 1.3
  pitch_deg: -10.0
  kinect_v2:
    # Depth to 8 m: the Kinect v2 SDK reports depth beyond its 4.5 m "max reliable distance"
    # (DepthFrameSource.DepthMaxReliableDistance), and the far half of the room is at 5-8 m.
    range: {max_m: 8.0}
robot:
  position_m: [0.0, 0.0]
  motion: static
agents:
  # Two on the bench side by side, one on the chair, all facing the sensor.
  - {id: 1, path_m: [[3.7, 1.4]], pose: sitting, facing_deg: 180}
  - {id: 2, path_m: [[3.7, 2.05]], pose: sitting, facing_deg: 180, kind: person, height_m: 1.62}
  - {id: 3, path_m: [[2.4, -2.08]], pose: sitting, facing_deg: 160}
  # Leaning back against the pillar; bending; crouching beside someone standing.
  - {id: 4, path_m: [[3.85, -2.5]], pose: leaning, facing_deg: 180}
  - {id: 5, path_m: [[3.0, 0.6]], pose: bending, facing_deg: 150}
  - {id: 6, path_m: [[2.2, -0.9]], pose: crouching, facing_deg: 200}
  - {id: 7, kind: standing, path_m: [[2.2, -1.45]], facing_deg: 120}
  # A group of three talking, facing each other; two touching (an arm round the shoulder).
  - {id: 8, path_m: [[5.5, -2.6]], pose: talking, facing_deg: 0}
  - {id: 9, path_m: [[6.1, -3.0]], pose: talking, facing_deg: 146}
  - {id: 10, path_m: [[6.1, -2.2]], pose: talking, facing_deg: 214}
  - {id: 11, path_m: [[6.8, 0.0]], pose: touching, facing_deg: 180}
  - {id: 12, kind: standing, path_m: [[6.8, 0.55]], facing_deg: 180}
  # Waving; walking with hands up, with a box, with a bag; running.
  - {id: 13, path_m: [[8.0, 1.0]], pose: waving, facing_deg: 190}
  - {id: 14, path_m: [[2.0, 2.8], [7.5, 2.8]], end: bounce, speed_mps: 1.0, pose: hands_up}
  - {id: 15, path_m: [[8.5, -1.3], [1.5, -1.3]], end: bounce, speed_mps: 1.0, pose: carrying_box}
  - {id: 16, path_m: [[1.8, -0.2], [4.6, -0.2]], end: bounce, speed_mps: 1.1, pose: carrying_bag}
  - {id: 17, path_m: [[1.5, 3.8], [8.5, 3.8]], end: bounce, speed_mps: 3.0, pose: running}
perception:
  methods: [head_vfh_svm, pcl_people, euclidean_clusters]
  head_vfh_svm: {model_path: models/head_vfh_svm.yml}   # bash scripts/train_models.sh runs/train_models head_vfh_svm
  pcl_people: {model_path: models/pcl_people_hog.yaml}  # bash scripts/train_models.sh runs/train_models pcl_people

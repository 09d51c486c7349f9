# A scene like PCL's five_people frame (a Kinect v1-class sensor; ../shared/data/real-depth):
# five people walking away down a corridor 3.6 m wide at 1.8-3.1 m from the sensor, the end
# wall at 9.8 m, the depth registered into the colour camera as the real cloud is. For
# `crowdbench sensor-compare five_people.pcd --scene configs/five_people.yaml`.
name: five_people
seed: 5
duration_s: 1.0
frame_rate_hz: 15
scene:
  hall:
    min_m: [-0.5, -1.8]
    max_m: [9.8, 1.8]
    wall_height_m: 2.8
sensor:
  model: kinect_v1
  height_m: 1.5
  pitch_deg: -6.0
  kinect_v1:
    registration: {enabled: true}
agents:  # placed where the real frame's five stand (their image columns and depths)
  - {id: 1, path_m: [[2.2, 0.92], [8.2, 0.92]], speed_mps: 1.0, height_m: 1.80}
  - {id: 2, path_m: [[2.7, 0.62], [8.7, 0.62]], speed_mps: 1.0, height_m: 1.65}
  - {id: 3, path_m: [[3.2, -0.06], [9.2, -0.06]], speed_mps: 1.0, height_m: 1.78}
  - {id: 4, path_m: [[3.1, -0.57], [9.1, -0.57]], speed_mps: 1.0, height_m: 1.75}
  - {id: 5, path_m: [[2.0, -0.80], [8.0, -0.80]], speed_mps: 1.0, height_m: 1.82}
perception:
  methods: [euclidean_clusters]

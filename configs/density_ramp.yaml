# A density ramp for stress sweeps: the density in the sensor's field of view out to 5 m rises
# from 0.25 to 2 persons/m² over 60 s, fed by two opposing flows along a wide corridor.
# Watch recall fall in frames.csv as the crowd thickens. Schema: docs/scenario.md.
name: density_ramp
seed: 77
duration_s: 60
frame_rate_hz: 10

scene:
  hall:
    min_m: [-2.0, -5.0]
    max_m: [22.0, 5.0]

sensor:
  model: kinect_v1
  height_m: 1.2
  pitch_deg: -8.0

flows:
  - name: left_to_right
    source: {min_m: [0.5, -4.8], max_m: [9.0, -3.2]}
    sink: {min_m: [0.5, 3.5], max_m: [9.0, 4.8]}
    kinds: {person: 0.85, child: 0.05, wheelchair: 0.03, crutches: 0.04, walking_frame: 0.03}
    group_share: 0.6
    capacity: 150
  - name: right_to_left
    source: {min_m: [0.5, 3.2], max_m: [9.0, 4.8]}
    sink: {min_m: [0.5, -4.8], max_m: [9.0, -3.5]}
    kinds: {person: 0.85, child: 0.05, wheelchair: 0.03, crutches: 0.04, walking_frame: 0.03}
    group_share: 0.6
    capacity: 150

density:
  - name: sensor_view_5m
    region: {sensor_range_m: 5.0}
    target_ppm2: [[0, 0.25], [60, 2.0]]
    flows: [left_to_right, right_to_left]

perception:
  methods: [euclidean_clusters]

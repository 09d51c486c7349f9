# Rush hour in a light-rail station hall (the setting of seed 000): people leave two platforms
# and walk through the hall to two exits, about 70 % of them in groups of 2–6, with
# wheelchairs, pushed wheelchairs, crutches, walking frames and children among them. The flows
# are fed to hold 1 person/m² in the sensor's field of view out to 5 m (docs/crowds.md says how
# closely they do). Schema: docs/scenario.md.
name: station_rush_hour
seed: 2024
duration_s: 20
frame_rate_hz: 15

scene:
  hall:
    min_m: [-2.0, -8.0]
    max_m: [20.0, 8.0]
    wall_height_m: 4.0
  pillars:
    - {center_m: [12.0, 4.5], radius_m: 0.35}
    - {center_m: [12.0, -4.5], radius_m: 0.35}
    - {center_m: [16.0, 4.5], radius_m: 0.35}
    - {center_m: [16.0, -4.5], radius_m: 0.35}

# The sensor rides on a robot standing by the exits; the crowd walks around it.
robot:
  position_m: [0.0, 0.0]
  footprint: {shape: disc, radius_m: 0.25}

sensor:
  model: kinect_v1
  height_m: 1.2
  pitch_deg: -8.0

# People step off the two platform stairs (6.5–10 m ahead of the sensor) and walk through the
# hall towards the two exits beside the sensor; the streams come at it side by side and part
# 4 m in front of it.
flows:
  - name: platform_1
    source: {min_m: [6.5, 1.0], max_m: [10.0, 7.5]}
    via_m: [[4.0, 0.9]]
    sink: {min_m: [-1.9, 2.5], max_m: [-0.5, 7.8]}
    kinds: {person: 0.78, child: 0.06, wheelchair: 0.04, push_wheelchair: 0.03, crutches: 0.05, walking_frame: 0.04}
    group_share: 0.7
  - name: platform_2
    source: {min_m: [6.5, -7.5], max_m: [10.0, -1.0]}
    via_m: [[4.0, -0.9]]
    sink: {min_m: [-1.9, -7.8], max_m: [-0.5, -2.5]}
    kinds: {person: 0.78, child: 0.06, wheelchair: 0.04, push_wheelchair: 0.03, crutches: 0.05, walking_frame: 0.04}
    group_share: 0.7

density:
  - name: sensor_view_5m
    region: {sensor_range_m: 5.0}
    target_ppm2: 1.0
    flows: [platform_1, platform_2]

# A family of four walks in from the far end; at 6 s two of them split off to the other exit,
# and a traveller waiting by the pillar joins the other two at 9 s. Someone stops for 4 s.
agents:
  - {id: 1, motion: social_force, path_m: [[15.0, 0.6], [4.0, 0.6], [-1.5, 4.5]], speed_mps: 1.2, end: leave}
  - {id: 2, motion: social_force, path_m: [[15.0, -0.2], [4.0, 0.6], [-1.5, 4.5]], speed_mps: 1.3, end: leave}
  - {id: 3, kind: child, motion: social_force, path_m: [[15.8, 0.3], [4.0, 0.6], [-1.5, 4.5]], end: leave}
  - {id: 4, motion: social_force, path_m: [[15.8, -0.5], [4.0, 0.6], [-1.5, 4.5]], speed_mps: 1.2, end: leave}
  - {id: 5, motion: social_force, path_m: [[5.5, 2.2]], speed_mps: 1.2}   # waiting
  - {id: 6, motion: social_force, path_m: [[12.0, -2.0], [3.0, -1.0], [-1.5, -4.5]], speed_mps: 1.1, end: leave}

groups:
  - {id: 1, agents: [1, 2, 3, 4]}

events:
  - {time_s: 6.0, type: split, group: 1, agents: [3, 4], new_group: 2, route_m: [[3.0, -0.8], [-1.5, -4.5]]}
  - {time_s: 9.0, type: join, agent: 5, group: 1}
  - {time_s: 3.0, type: stop, agent: 6, duration_s: 4.0}

crowd:
  warmup_s: 60           # the hall has filled and the density settled before the first frame

perception:
  methods: [crowd_flow, hog, euclidean_clusters]   # seed 000, its HOG baseline, seed 002

scoring:
  match_radius_m: 0.5
  min_visibility: 0.25
  min_visible_px: 150

# 1.5 persons/m² held for 30 s in the middle of a corridor fed from two platforms and left
# through one end, mixed kinds and groups, plus people crossing it: the crowd scenario test
# asserts the density, no interpenetration and nobody frozen while their way is free.
name: dense_corridor
seed: 21
duration_s: 30
frame_rate_hz: 10
scene:
  hall: {min_m: [0, -4], max_m: [20, 4]}
sensor: {position_m: [0.3, 0], height_m: 1.2}
flows:
  - name: platform_a
    source: {min_m: [0.3, 0.1], max_m: [4.5, 3.8]}
    sink: {min_m: [19, -3.7], max_m: [19.8, 3.7]}
    kinds: {person: 0.75, child: 0.07, wheelchair: 0.05, push_wheelchair: 0.03, crutches: 0.05, walking_frame: 0.05}
    group_share: 0.7
  - name: platform_b
    source: {min_m: [0.3, -3.8], max_m: [4.5, -0.1]}
    sink: {min_m: [19, -3.7], max_m: [19.8, 3.7]}
    kinds: {person: 0.75, child: 0.07, wheelchair: 0.05, push_wheelchair: 0.03, crutches: 0.05, walking_frame: 0.05}
    group_share: 0.7
density:
  - name: middle
    region: {min_m: [5, -3.5], max_m: [16, 3.5]}
    target_ppm2: 1.5
    flows: [platform_a, platform_b]
perception:
  methods: []

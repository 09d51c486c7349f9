# 1.5 persons/m² for 30 s: 126 people of mixed kinds walk to and fro between random points of
# a closed 12 m × 7 m hall, crossing in every direction. The crowd scenario test asserts no
# interpenetration and nobody frozen or oscillating in place while their way is free.
name: dense_hall
seed: 21
duration_s: 30
frame_rate_hz: 10
scene:
  hall: {min_m: [0, -3.5], max_m: [12, 3.5]}
robot: {position_m: [0.3, 0]}
sensor: {height_m: 1.2}
spawner:
  count: 126
  motion: social_force
  region_min_m: [0, -3.5]
  region_max_m: [12, 3.5]
  min_leg_m: 4.0
  kinds: {person: 0.8, child: 0.06, wheelchair: 0.04, crutches: 0.05, walking_frame: 0.05}
perception:
  methods: []

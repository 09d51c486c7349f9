# A sensor 0.5 m above the floor pitched 25° up: it sees no floor, so the point-cloud method
# finds no ground plane and gives nothing; the summary must say so (tests/apps/cli_test.cc).
name: sensor_pitched_up
duration_s: 0.4
sensor: {height_m: 0.5, pitch_deg: 25}
agents:
  - {id: 1, path_m: [[3, 0.5], [3, -0.5]], speed_mps: 0.5}
perception: {methods: [euclidean_clusters]}

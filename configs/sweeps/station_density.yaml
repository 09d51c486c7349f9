# Recall and Covered against crowd density in the station hall (seed 000's Fig. 7 as a sweep):
# the density held in the sensor's field of view out to 5 m, from 0.25 to 2.5 persons/m² in 8
# steps, 5 seeds per step, 45 frames (3 s) per run. docs/sweeps.md.
name: station_density
scenario: configs/station_rush_hour.yaml
seeds: [1, 2, 3, 4, 5]
frames: 45
axes:
  - key: density[0].target_ppm2
    from: 0.25
    to: 2.5
    steps: 8
plots:
  - x: density[0].target_ppm2
    y: [recall, groups.covered_share, groups.detected_share, crowd.density.0.steady_mean_ppm2]

# A valid crowd scenario for scenario_test: social-force agents in a group, an event, one flow
# of mixed kinds feeding a density region (the sensor's view) with a ramp, and crowd settings.
name: crowd_flows
seed: 5
duration_s: 2
agents:
  - {id: 1, motion: social_force, path_m: [[2, -1], [10, -1]]}
  - {id: 2, motion: social_force, path_m: [[2, -0.4], [10, -0.4]], speed_mps: 1.1}
  - {id: 2500, kind: child, motion: social_force, path_m: [[3, 2], [9, 2]], end: leave}
groups:
  - {id: 7, agents: [1, 2]}
events:
  - {time_s: 1.5, type: join, agent: 2500, group: 7}
flows:
  - name: east
    source: {min_m: [0, -3], max_m: [1, 3]}
    sink: {min_m: [15, -3], max_m: [16, 3]}
    via_m: [[8, 0]]
    rate_pps: 0.4
    kinds: {person: 3, wheelchair: 1}
    group_share: 0.3
density:
  - name: view
    region: {sensor_range_m: 4}
    target_ppm2: [[0, 0.3], [10, 0.8]]
    flows: [east]
    prefill: false
crowd:
  substep_s: 0.05
  social_force: {fluctuation_mps2: 0.2}
perception:
  methods: []

# The bench's own scenario checks that a run's report states, run as a CI job runs a user's
# suite (ctest: scenario_suite). Each bound is derived from the scene, as the comments say; the
# checks that need a frame's or an agent's ground truth stay in tests/scenarios/.
#   crowdbench test configs/suites/scenarios.yaml --jobs 2 --junit runs/scenarios.xml
name: scenarios
cases:
  # Three walkers in lanes 1 m apart (y = -1, 0, 1), 2.6 to 5.2 m ahead, for 30 frames: nobody
  # hides anybody; the half field of view, atan(320 / 571) = 29.3 deg, spans |y| <= 1.46 m at
  # 2.6 m, past the outer lane's edge at 1.24 m; the camera (1.2 m, pitched -8 deg, fovy 45.6 deg)
  # sees up to 1.89 m high at 2.6 m, above the tallest (1.84 m); all within the 6 m range, each
  # thousands of pixels: all three required in every frame, 3 x 30 = 90 agent-frames.
  - scenario: configs/three_walkers.yaml
    checks:
      - methods.euclidean_clusters.health.agent_frames.required == 90
      - methods.euclidean_clusters.recall >= 0.9
      - methods.euclidean_clusters.precision >= 0.9
      # A cluster of a person's points has its floor centroid over the footprint disc (radius
      # 0.23 H / 1.75 m, 0.242 m for the 1.84 m walker), well inside the 0.5 m match radius.
      - methods.euclidean_clusters.position_error_m.mean <= 0.25
  # A man walking 4.5 m behind a pillar (radius 0.35 m at 2.5 m), two others in the open, 30
  # frames: the pillar spans asin(0.35 / 2.5) = +-8.05 deg from the sensor, |y| <= 0.64 m at
  # 4.5 m, wider than his footprint (radius 0.23 m), and taller than anyone: in view in every
  # frame, not one pixel of him seen (30 agent-frames hidden); the two others, with nothing
  # between them and the sensor, required in every frame (2 x 30) and seen whole.
  - scenario: configs/behind_pillar.yaml
    checks:
      - ground_truth.agent_frames_in_view_but_hidden == 30
      - methods.euclidean_clusters.health.agent_frames.required == 60
      - ground_truth.mean_visibility_when_seen >= 0.5

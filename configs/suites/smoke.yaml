# An example suite for `crowdbench test` (docs/suites.md): the two detectors of the quick start
# and of seed 002's scenes, each with a floor a regression would break, and the run's speed.
#   crowdbench test configs/suites/smoke.yaml --jobs 2 --junit runs/smoke.xml
name: smoke
cases:
  - scenario: configs/default.yaml
    frames: 60
    checks:
      - methods.euclidean_clusters.recall >= 0.8
      - methods.euclidean_clusters.precision >= 0.8
      - timing.frames == 60
      - timing.per_frame_ms.total.median_ms <= 1000   # a frame of the whole bench, generous for any machine
  - scenario: configs/ktp_still.yaml
    seed: 101
    frames: 300
    checks:
      - methods.head_vfh_svm.heads.ap >= 0.3
      - methods.pcl_people.heads.ap >= 0.6
      - methods.head_vfh_svm.heads.eer.rate >= 0.3

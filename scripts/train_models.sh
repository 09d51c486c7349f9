#!/usr/bin/env bash
# Makes the shipped weights of one of seed 001's detectors from the bench's own export
# (docs/mobility_aids.md):
#   aid_net       the paper's own learned detector: models/aid_net_{depth,rgb}.pt (about 25 min
#                 on 2 cores left to it);
#   proposal_net  its prior pipeline's crop classifier [ref. 18] on depth-cluster proposals:
#                 models/proposal_net_{depth,rgb}.pt (about 25 min).
#   head_vfh_svm  seed 002's head classifier (VFH + RBF SVM): models/head_vfh_svm.yml from the
#                 KTP-like and the poses scenes, seeds 1..3 (about 6 min), then scored by runs
#                 of each scene at seed 101, which no training image came from (docs/head_detector.md).
#   pcl_people    its peer, PCL's people detector (HOG + linear SVM): models/pcl_people_hog.yaml
#                 from the same export (about 5 min), then the same runs (docs/pcl_people.md).
# Steps:
#   1. export the hospital corridor, the station at rush hour and the density ramp, seeds 1..8,
#      60 samples each (every 5th frame): 1440 images, split 0.8:0.1:0.1 by scenario and seed
#      (once: both detectors train on the same images);
#   2. train the depth (DepthJet) and the RGB model on its train split, each scored on val, with
#      class-balanced weights (the export is mostly pedestrians);
#   3. score both on the test split (the sequences no training image came from), and on scenes
#      of the robot driving into the crowds at seeds 101..103 (hospital_corridor_tracking,
#      station_patrol: a moving camera, 120 images).
#   bash scripts/train_models.sh [WORK_DIR] [DETECTOR]   (default: runs/train_models, aid_net;
#                                      the dataset, the reports and the evaluations stay there)
# Needs a built ./build/crowdbench (bash scripts/setup.sh). Stopped, it goes on where it was:
# the export and the trainings are resumable. The models' training reports stay beside them
# (models/*.pt.training/report.md); their checkpoints are not kept in the repository.
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:-runs/train_models}
detector=${2:-aid_net}
cb=./build/crowdbench
case "$detector" in
  aid_net) epochs=${CROWDBENCH_TRAIN_EPOCHS:-20} ;;
  proposal_net) epochs=${CROWDBENCH_TRAIN_EPOCHS:-4} ;;
  head_vfh_svm) model=models/head_vfh_svm.yml ;;
  pcl_people) model=models/pcl_people_hog.yaml ;;
  *) echo "train_models.sh: DETECTOR is aid_net, proposal_net, head_vfh_svm or pcl_people, not $detector" >&2; exit 1 ;;
esac
mkdir -p "$work" models
if [ "$detector" = head_vfh_svm ] || [ "$detector" = pcl_people ]; then
  scenes=(configs/ktp_still.yaml configs/ktp_translation.yaml configs/ktp_rotation.yaml configs/ktp_arc.yaml
          configs/poses.yaml)
  # Every 24th frame of each scene and seed (60 samples), split by sequence 0.8:0.2 (train, val).
  [ -d "$work/heads_dataset" ] ||
    "$cb" export "${scenes[@]}" --seeds 1..3 --frames-per-scenario 60 --every 24 --jobs 2 --split 0.8:0.2:0 \
      --formats coco --out "$work/heads_dataset"
  if [ ! -f "$model" ] || [ -n "${CROWDBENCH_FORCE:-}" ]; then
    "$cb" train "$work/heads_dataset" --detector "$detector" --out "$model" ${CROWDBENCH_FORCE:+--force}
  fi
  # Each scene at a seed no training image came from: report.json's "heads", METHOD_heads.png.
  for scene in "${scenes[@]}"; do
    "$cb" run "$scene" --seed 101 --out "$work/heads_$(basename "$scene" .yaml)" --force
  done
  exit 0
fi
[ -d "$work/dataset" ] ||
  "$cb" export configs/hospital_corridor.yaml configs/station_rush_hour.yaml configs/density_ramp.yaml \
    --seeds 1..8 --frames-per-scenario 60 --every 5 --jobs 2 --formats coco --out "$work/dataset"
for modality in depth rgb; do
  model=models/${detector}_$modality.pt
  # A model already there is kept (CROWDBENCH_FORCE=1 trains it again); a stopped training resumes.
  if [ ! -f "$model" ] || [ -n "${CROWDBENCH_FORCE:-}" ]; then
    "$cb" train "$work/dataset" --detector "$detector" --modality "$modality" --epochs "$epochs" \
      --class-balance 0.9999 --out "$model" ${CROWDBENCH_FORCE:+--force}
  fi
  "$cb" evaluate "$model" "$work/dataset" --split test --out "$work/evaluate_${detector}_$modality" --force
done
[ -d "$work/heldout" ] ||
  "$cb" export configs/hospital_corridor_tracking.yaml configs/station_patrol.yaml --seeds 101..103 \
    --frames-per-scenario 20 --every 5 --jobs 2 --split 0:0:1 --formats coco --out "$work/heldout"
for modality in depth rgb; do
  "$cb" evaluate "models/${detector}_$modality.pt" "$work/heldout" --split test \
    --out "$work/heldout_${detector}_$modality" --force
done

#pragma once
// What the head trainings (train_heads.h, train_pcl_people.h) read from an export's image: its
// depth as a cloud or as a whole sensor frame, its heads split into those taught and scored and
// those hardly seen, and the training report folder beside a model.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/dataset_reader.h"
#include "render/sensor_frame.h"
#include "scoring/head_score.h"

namespace crowdbench::apps {

/// The camera-frame points of the image's 16-bit depth PNG (millimetres, 0 = no depth).
/// @throws Error when the PNG is missing, not 16-bit or not the labels' size.
pcl::PointCloud<pcl::PointXYZ> DepthPointsOf(const DatasetImage& d);

/// The image as the sensor gave it: colour (registered to depth), depth in metres, the organised
/// cloud, the intrinsics; the robot's base (X_FC's floor frame) stands in for the world, so that
/// X_WC = X_BC = X_FC. @throws Error when a PNG is missing or of the wrong size or type.
render::SensorFrame SensorFrameOf(const DatasetImage& d);

/// An image's heads: those of objects seen at least `min_visibility` and inside the image
/// (taught and scored), and the others (neither: a candidate on one is left out).
struct ImageHeads {
  std::vector<Eigen::Vector3d> counted_C, other_C;
  std::vector<const DatasetHead*> counted;
  std::vector<double> counted_visibility;
};
ImageHeads HeadsOf(const DatasetImage& d, double min_visibility);

/// Whether `p` lies within `r_m` of one of `heads`.
bool NearAny(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& heads, double r_m);

/// The image's heads as seed 002's scoring takes them (frame `frame`, camera frame for world):
/// the counted ones, and the others as ignored.
std::vector<scoring::HeadLabel> HeadLabelsOf(int frame, const DatasetImage& d, double min_visibility);

/// The two splits a head training reads. `camera` empty: the dataset's only camera, set in
/// place. Each split cut to its first `max_train` / `max_val` images (0: all).
/// @throws Error (one line): not a dataset, several cameras and none chosen, a split empty.
struct TrainingSplits {
  std::vector<DatasetImage> train, val;
};
TrainingSplits ReadTrainingSplits(const std::filesystem::path& dataset, std::string* camera, int max_train, int max_val);

/// "WHAT: N images" on stderr when a split is done; on a terminal (`progress`) a counter too.
void ShowProgress(bool progress, const char* what, size_t done, size_t total);

/// Every sample labelled +1, and every k-th of the others, k as small as fits in `most`.
template <typename Sample>
std::vector<Sample> CappedSamples(std::vector<Sample> all, int most, int positives) {
  const int others = static_cast<int>(all.size()) - positives;
  const int room = most - positives > 1 ? most - positives : 1;
  if (others <= room) return all;
  const int step = (others + room - 1) / room;
  std::vector<Sample> kept;
  int seen = 0;
  for (Sample& x : all)
    if (x.label > 0 || seen++ % step == 0) kept.push_back(std::move(x));
  return kept;
}

/// MODEL.training/ of a head training: `dir` made, then report.json (`fields` after what every
/// head training reports), report.md and heads.png (the val split's curve), each written to a
/// temporary name and renamed.
struct TrainingReport {
  std::string command, detector, camera;
  std::filesystem::path model, dataset;
  int train_images = 0, val_images = 0, train_heads = 0;
};
void WriteTrainingReport(const std::filesystem::path& dir, const TrainingReport& r, const nlohmann::ordered_json& fields,
                         const std::string& markdown, const scoring::HeadScore& val);

/// MODEL.training beside `model`, checked to hold only what a training writes (`files`): a
/// folder of anything else is refused (one line), never emptied. Not created here.
std::filesystem::path TrainingFolder(const std::filesystem::path& model, std::initializer_list<const char*> files);

}  // namespace crowdbench::apps

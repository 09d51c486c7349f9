#pragma once
// PCL's own people detector as a peer baseline: Munaro & Menegatti's ground-based people
// detection (seed 002's ref. [8]), pcl::people::GroundBasedPeopleDetectionApp<PointXYZRGBA>,
// run as PCL ships it, with its HOG linear SVM trained on the bench's data (hog_svm.h).
//
// Per frame:
//   1. the frame's organised XYZRGB cloud copied to PointXYZRGBA (alpha 255), NaN kept (the app
//      takes its RGB image from the organised cloud);
//   2. the floor: instead of the app's three clicked points, the bench's RANSAC plane
//      (ground_plane::FitGroundPlane, vertical from the sensor's pose, on the valid points
//      voxelised at voxel_m); the last frame's plane is kept when RANSAC fails;
//   3. app.compute(): voxel grid (voxel_m, z in [0, 50] m), the points within 2·voxel_m of the
//      floor removed (and the floor refined on them), Euclidean clusters (2·voxel_m), head-based
//      sub-clustering (heads 0.3 m apart), person height in [min_height_m, max_height_m], the
//      HOG + SVM confidence of each cluster's window (hog_features.h);
//   4. clusters whose confidence > min_confidence become detections.
// PCL's app settings not in the config keep PCL's defaults: sampling factor 1, cluster width
// 0.1–8 m (its app's setPersonClusterLimits), head centroid on, landscape sensor, FOV 0–50 m.
//
// One detection per person cluster (PersonCluster, in the camera frame C, then the world):
//   p_W      getTBottom(): the floor point below the cluster's head centroid (the centroid of
//            its points in the top 1/8 of its height), along the floor's normal;
//   height_m getHeight(): the cluster's highest point above the floor (PCL's refined floor);
//   head_W   the head centre estimate: getTTop() (the point at height_m above getTBottom(),
//            along the normal) lowered by half a head, PCL's head being 1/8 of the height:
//            head_W = TTop − (height_m / 16)·n_up = TBottom + (15/16)·height_m·n_up.
//            (getTop() is (head centroid x, min y, head centroid z) in the camera frame: the
//            same point for a level camera, off the vertical through the head for a tilted
//            one, so TTop is used.)
//   score    1 / (1 + e^−confidence) of getPersonConfidence() (the SVM's margin: 0.5 at its
//            boundary; the default min_confidence −1.5 is a score of 0.18);
//   points   the cluster's voxels.
// Clusters at or below min_confidence go to PerceptionOutput::rejected, for the curve over the
// score (with a model only).
// Every person cluster, kept or not, with its HOG window and confidence: the extension
// (PclPeopleOutput). Without a model file (model_path empty) the app runs with zero weights, so
// the clusters are formed and counted, and health.why_nothing says that they are unclassified; a model_path that cannot be
// read or is not PersonClassifier's format throws at construction (ConfigError naming
// perception.pcl_people.model_path, one line naming the file).

#include <memory>
#include <optional>
#include <string>

#include "common/config.h"
#include "perception/method.h"
#include "perception/pcl_people/hog_features.h"
#include "perception/registry.h"

namespace crowdbench::perception::pcl_people {

/// One of PCL's person clusters, kept or not: what the app classified and how.
struct PclCluster {
  /// The window the app handed to PersonClassifier::evaluate (the projections of getTTop,
  /// getTBottom and getTCenter): ComputeHog(frame.bgr, window) is the descriptor it scored, so
  /// clusters matched to the truth give training windows as the app cuts them.
  PersonWindow window;
  double confidence = 0;  ///< getPersonConfidence() (a float in PCL); NaN without a model.
  Eigen::Vector2d p_W{0, 0};  ///< getTBottom(), world frame.
  Eigen::Vector3d head_W{0, 0, 0};  ///< The head centre estimate (Detection::head_W, above).
  double height_m = 0;        ///< getHeight().
  int points = 0;
};

/// PerceptionOutput::extension of pcl_people: every person cluster of the frame, in PCL's order.
struct PclPeopleOutput {
  std::vector<PclCluster> clusters;
};

struct PclPeopleConfig {
  /// PersonClassifier's HOG SVM file (WriteHogSvm; relative paths: from the current folder);
  /// empty: none, said in health.
  std::string model_path;
  double min_confidence = -1.5;  ///< PCL's app: --conf, default −1.5.
  double voxel_m = 0.06;         ///< PCL's default voxel size.
  double min_height_m = 1.3;     ///< PCL's defaults (--min_h, --max_h).
  double max_height_m = 2.3;
  void Serialize(config::Archive& a);
};

/// A detection's score from the SVM's confidence: 1 / (1 + e^−confidence).
double ScoreOfConfidence(double confidence);

/// The method's entry in the registry: "pcl_people".
MethodInfo Info();

class PclPeople final : public Method {
 public:
  /// Loads the model when model_path is given. @throws ConfigError naming
  /// perception.pcl_people.model_path when it cannot be read or is not PersonClassifier's.
  explicit PclPeople(const PclPeopleConfig& config = {});
  ~PclPeople() override;
  std::string name() const override;
  /// Stages (ms): convert, voxel, ground, pcl (the app's compute), detect. Counts: points_valid,
  /// points_voxel, clusters (PCL's person clusters), people (those above min_confidence).
  PerceptionOutput Process(const render::SensorFrame& current,
                           const render::SensorFrame* previous) override;

 private:
  struct Pcl;  // PCL's app and the clouds it works on (its headers stay out of this one)
  PclPeopleConfig config_;
  bool has_model_ = false;
  std::unique_ptr<Pcl> pcl_;
  std::optional<Eigen::Vector4d> last_plane_C_;  ///< Kept when RANSAC fails on a frame.
};

}  // namespace crowdbench::perception::pcl_people

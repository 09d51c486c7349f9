#include "perception/head_detector/head_detector.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "common/stopwatch.h"

namespace crowdbench::perception::head_detector {

namespace {

constexpr const char* kName = kModelName;  // the method and its model file
constexpr const char* kModelKey = "perception.head_vfh_svm.model_path";

std::optional<HeadSvm> LoadModel(const std::string& path) {
  if (path.empty()) return std::nullopt;
  try {
    return HeadSvm::Load(path);
  } catch (const Error& e) {
    throw ConfigError(kModelKey, e.what());
  }
}

// The valid points of the organised cloud within range, as euclidean_clusters takes them, into
// `cloud` (kept between frames: a fresh 640 × 480 cloud costs more in page faults than copying).
void ValidPoints(const render::SensorFrame& frame, double max_range_m,
                 pcl::PointCloud<pcl::PointXYZ>* cloud) {
  cloud->clear();
  const float max_range = static_cast<float>(max_range_m);
  for (const auto& p : frame.cloud->points) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && p.z <= max_range)
      cloud->push_back(pcl::PointXYZ(p.x, p.y, p.z));
  }
}

Detection ToDetection(const ScoredHead& h, const Eigen::Isometry3d& X_WC,
                      const std::optional<Eigen::Vector4d>& plane_C) {
  Detection d;
  const Eigen::Vector3d& head_C = h.candidate.head_C;
  d.head_W = X_WC * head_C;
  if (plane_C) {
    d.height_m = plane_C->head<3>().dot(head_C) + (*plane_C)[3];
    d.p_W = (X_WC * Eigen::Vector3d(head_C - d.height_m * plane_C->head<3>())).head<2>();
  } else {  // no floor seen yet: the world's, z = 0
    d.height_m = d.head_W->z();
    d.p_W = d.head_W->head<2>();
  }
  d.score = h.score;
  d.points = h.candidate.sizes.head;
  const HeadCandidate& k = h.candidate;
  if (!k.box_A.isEmpty()) {
    perception::OrientedBox box;
    box.X_WB = X_WC * k.X_CA * Eigen::Translation3d(k.box_A.center());
    box.half_m = k.box_A.sizes() / 2;
    d.head_box_W = box;
  }
  return d;
}

// "If the same head portion is present in two different slices … they are both classified as
// people" (III-F): those at or above min_score, before the merge.
std::vector<ScoredHead> People(std::vector<ScoredHead> scored, double min_score) {
  std::vector<ScoredHead> people;
  for (ScoredHead& h : scored)
    if (h.score >= min_score) people.push_back(std::move(h));
  return people;
}

std::string WhyNothing(const Extraction& ex, int heads) {
  if (ex.counts.at("points_above_floor") == 0) return "no points above the floor";
  if (ex.candidates.empty()) return "no head section in any cluster slice";
  if (heads == 0) return "no head section classified as a head";
  return "";
}

}  // namespace

void HeadDetectorConfig::Serialize(config::Archive& a) {
  a.Visit({"model_path", "model file of the head SVM (HeadSvm::Save); empty: none, said in health"},
          &model_path);
  extraction.Serialize(a);
  a.Visit({"min_score", "heads scored below it are no detections, only points of the score curve (0.5: the SVM's decision)"}, &min_score,
          config::Closed(0, 1));
  a.Visit({"merge_overlap", "heads whose floor boxes overlap more (IoU) are merged (Sec. III-F)"},
          &merge_overlap, config::Closed(0, 1));
}

std::vector<ScoredHead> ScoreHeads(const std::vector<HeadCandidate>& candidates,
                                   const HeadSvm& svm) {
  std::vector<ScoredHead> out;
  out.reserve(candidates.size());
  for (const HeadCandidate& c : candidates) {
    const double margin = svm.Margin(c.vfh);
    out.push_back({c, margin, HeadSvm::ScoreOfMargin(margin)});
  }
  return out;
}

double FloorOverlap(const Eigen::AlignedBox2d& a, const Eigen::AlignedBox2d& b) {
  if (a.isEmpty() || b.isEmpty()) return 0;
  const Eigen::AlignedBox2d both = a.intersection(b);
  const double inter = both.isEmpty() ? 0.0 : both.volume();
  const double uni = a.volume() + b.volume() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

std::vector<ScoredHead> MergeHeads(std::vector<ScoredHead> heads, double min_overlap) {
  std::stable_sort(heads.begin(), heads.end(),
                   [](const ScoredHead& a, const ScoredHead& b) { return a.score > b.score; });
  std::vector<ScoredHead> kept;
  for (ScoredHead& h : heads) {
    const bool merged = std::any_of(kept.begin(), kept.end(), [&](const ScoredHead& k) {
      return FloorOverlap(k.candidate.floor_box_L, h.candidate.floor_box_L) > min_overlap;
    });
    if (!merged) kept.push_back(std::move(h));
  }
  return kept;
}

std::vector<ScoredHead> DetectHeads(const pcl::PointCloud<pcl::PointXYZ>& cloud_C,
                                    const Eigen::Vector3d& up_C, const HeadSvm& svm,
                                    const HeadDetectorConfig& config) {
  const Extraction ex = ExtractHeadCandidates(cloud_C, up_C, config.extraction);
  return MergeHeads(People(ScoreHeads(ex.candidates, svm), config.min_score), config.merge_overlap);
}

MethodInfo Info() {
  return Describe<HeadDetector, HeadDetectorConfig>(
      kName,
      "seed 002: pose-invariant heads (cluster slices, iterative PCA head sections, VFH + RBF SVM)",
      {.head_estimates = true});
}

HeadDetector::HeadDetector(const HeadDetectorConfig& c) : config_(c) {
  config::ValidateOrThrow(config_);
  svm_ = LoadModel(config_.model_path);
}

std::string HeadDetector::name() const { return kName; }

PerceptionOutput HeadDetector::Process(const render::SensorFrame& frame,
                                       const render::SensorFrame* /*previous*/) {
  PerceptionOutput out;
  Stopwatch sw;
  ValidPoints(frame, config_.extraction.max_range_m, &cloud_);
  const double convert_ms = sw.Lap();
  const Eigen::Vector3d up_C = ground_plane::UpInCamera(frame.X_WC);
  const Extraction ex = ExtractHeadCandidates(cloud_, up_C, config_.extraction, last_plane_C_);
  sw.Lap();
  if (ex.ground_fitted) last_plane_C_ = ex.ground_C;
  out.stage_ms = ex.stage_ms;
  out.stage_ms["voxel"] += convert_ms;
  out.counts = ex.counts;
  out.health.ground_plane = ex.ground_fitted;
  out.health.points_used = ex.counts.at("points_above_floor");
  out.ground_C = ex.ground_C;
  if (!svm_) {
    out.stage_ms["svm"] = out.stage_ms["merge"] = 0;
    out.health.why_nothing = "no model: perception.head_vfh_svm.model_path is empty, so " +
                             std::to_string(ex.candidates.size()) + " head candidates are unclassified";
    return out;
  }
  std::vector<ScoredHead> scored = ScoreHeads(ex.candidates, *svm_);
  out.counts["heads"] = static_cast<int>(People(scored, config_.min_score).size());
  out.stage_ms["svm"] = sw.Lap();
  // Merged by decreasing score over every candidate: a head is dropped only for a higher one,
  // so the heads kept (≥ min_score) are those of merging the heads alone (Sec. III-F); the
  // candidates below min_score that no higher one covers go to `rejected`, for the curve over
  // the score.
  const std::vector<ScoredHead> merged = MergeHeads(std::move(scored), config_.merge_overlap);
  out.stage_ms["merge"] = sw.Lap();
  for (const ScoredHead& h : merged)
    (h.score >= config_.min_score ? out.detections : out.rejected).push_back(ToDetection(h, frame.X_WC, ex.ground_C));
  out.counts["detections"] = static_cast<int>(out.detections.size());
  out.health.why_nothing = WhyNothing(ex, static_cast<int>(out.detections.size()));
  return out;
}

}  // namespace crowdbench::perception::head_detector

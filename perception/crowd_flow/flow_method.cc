#include "perception/crowd_flow/flow_method.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "common/stopwatch.h"
#include "perception/crowd_flow/lab_fill.h"
#include "perception/ground_plane/ground_plane.h"

namespace crowdbench::perception::crowd_flow {
namespace {

// A 3D point of the cloud at pixel (u, v) of `depth`, or, where the depth is invalid, at the
// depth of the L*a*b*-nearest valid pixel within k (Sec. 3.2). False when there is none.
bool PointAt(const render::SensorFrame& f, const cv::Mat& lab, int u, int v, int k,
             Eigen::Vector3d* p_C) {
  float z = f.depth_m.at<float>(v, u);
  if (!ValidDepth(z)) {
    const std::optional<LabMatch> m = FindLabNeighbour(f.depth_m, lab, v, u, k);
    if (!m) return false;
    z = m->depth_m;
  }
  *p_C = f.intrinsics.Unproject(u, v, z);
  return true;
}

}  // namespace

void CrowdFlowConfig::Validate() const {
  CB_CHECK(step_px >= 1 && step_px <= 64, "crowd_flow.step_px must lie in [1, 64]");
  CB_CHECK(lab_fill_radius_px >= 1 && lab_fill_radius_px <= 15,
           "crowd_flow.lab_fill_radius_px must lie in [1, 15]");
  CB_CHECK(robot_height_m > min_height_m && min_height_m >= 0,
           "crowd_flow: 0 <= min_height_m < robot_height_m required");
  CB_CHECK(max_range_m > 0, "crowd_flow.max_range_m must be > 0");
  CB_CHECK(change_persistence_s >= 0, "crowd_flow.change_persistence_s must be >= 0");
  CB_CHECK(costmap_resolution_m >= 0.01 && costmap_extent_m > 0 &&
               costmap_extent_m / costmap_resolution_m <= 4000,
           "crowd_flow: costmap_resolution_m >= 0.01 and at most 4000 cells across required");
  ground.Validate();
  dbscan.Validate();
  polygon.Validate();
  personal_space.Validate();
  tracker.Validate();
}

CrowdFlowMethod::CrowdFlowMethod(const CrowdFlowConfig& config)
    : config_(config), ground_(config.ground), tracker_(config.tracker) {
  config_.Validate();
  if (config_.flow == FlowAlgorithm::kDis)
    dis_ = cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_FAST);
}

perception::PerceptionOutput CrowdFlowMethod::Process(const render::SensorFrame& current,
                                                      const render::SensorFrame* previous) {
  perception::PerceptionOutput out;
  CrowdFlowOutput& own = out.extension.emplace<CrowdFlowOutput>();
  Stopwatch sw;
  // Ground plane (Sec. 3.1): from the current cloud, averaged over the first valid estimates.
  pcl::PointCloud<pcl::PointXYZ> xyz;
  xyz.reserve(current.cloud->size());
  for (const auto& p : current.cloud->points)
    if (std::isfinite(p.z)) xyz.push_back({p.x, p.y, p.z});
  const Eigen::Vector3d up_C = ground_plane::UpInCamera(current.X_WC);
  const std::optional<Eigen::Vector4d> plane = ground_.Update(xyz, up_C);
  if (plane) out.ground_C = *plane;
  out.stage_ms["ground"] = sw.Lap();

  cv::Mat grey, lab;
  cv::cvtColor(current.bgr, grey, cv::COLOR_BGR2GRAY);
  lab = BgrToLab(current.bgr);
  out.stage_ms["lab"] = sw.Lap();
  const bool have_previous = previous && previous->index == previous_index_ && !previous_grey_.empty();
  if (!have_previous || !plane) {
    previous_grey_ = grey;
    previous_lab_ = lab;
    previous_index_ = current.index;
    return out;
  }

  // Dense flow between the previous and the current image.
  cv::Mat flow;
  if (config_.flow == FlowAlgorithm::kDis) {
    dis_->calc(previous_grey_, grey, flow);
  } else {
    // Farnebäck with OpenCV's usual parameters: pyramid 0.5 × 3 levels, window 15, 3 iterations,
    // polynomial neighbourhood 5 with σ 1.2.
    cv::calcOpticalFlowFarneback(previous_grey_, grey, flow, 0.5, 3, 15, 3, 5, 1.2, 0);
  }
  out.stage_ms["flow"] = sw.Lap();

  // Sampled vectors lifted to 3D, cut by height, projected on the plane, in world x, y.
  const Eigen::Vector3d n_C = plane->head<3>();
  const double d_C = (*plane)[3];
  const int step = config_.step_px, k = config_.lab_fill_radius_px;
  const int w = current.bgr.cols, h = current.bgr.rows;
  std::vector<FlowVector> vectors;
  std::vector<FlowSample> samples;
  auto on_floor = [&](const Eigen::Vector3d& p_C, const Eigen::Isometry3d& X_WC,
                      Eigen::Vector2d* xy) {
    const double height = n_C.dot(p_C) + d_C;
    if (height > config_.robot_height_m || height < config_.min_height_m) return false;
    if (p_C.z() > config_.max_range_m) return false;
    const Eigen::Vector3d on_plane = p_C - height * n_C;
    *xy = (X_WC * on_plane).head<2>();
    return true;
  };
  for (int v = step / 2; v < h; v += step) {
    const cv::Vec2f* f = flow.ptr<cv::Vec2f>(v);
    for (int u = step / 2; u < w; u += step) {
      const float qu = u + f[u][0], qv = v + f[u][1];
      const int qi = static_cast<int>(std::lround(qu)), qj = static_cast<int>(std::lround(qv));
      if (qi < 0 || qj < 0 || qi >= w || qj >= h) continue;
      Eigen::Vector3d p_C, q_C;
      if (!PointAt(*previous, previous_lab_, u, v, k, &p_C)) continue;
      if (!PointAt(current, lab, qi, qj, k, &q_C)) continue;
      Eigen::Vector2d p_W, q_W;
      if (!on_floor(p_C, previous->X_WC, &p_W) || !on_floor(q_C, current.X_WC, &q_W)) continue;
      vectors.push_back({p_W, q_W});
      FlowSample s;
      s.start_px = {static_cast<float>(u), static_cast<float>(v)};
      s.end_px = {qu, qv};
      s.start_W = p_W;
      s.end_W = q_W;
      samples.push_back(s);
    }
  }
  out.counts["flow_vectors"] = static_cast<int>(vectors.size());
  out.stage_ms["vectors"] = sw.Lap();

  // Groups of coherent motion (Sec. 3.3).
  const double dt_s = std::max(1e-3, current.t_s - previous->t_s);
  const DbscanResult clusters = Dbscan(vectors, dt_s, config_.dbscan);
  out.counts["groups"] = static_cast<int>(clusters.clusters.size());
  out.stage_ms["dbscan"] = sw.Lap();

  const Eigen::Vector3d axis_W = current.X_WC.linear().col(2);
  const double yaw = std::atan2(axis_W.y(), axis_W.x());
  const Eigen::Vector2d sensor_W = current.X_WC.translation().head<2>();
  std::vector<GroupObservation> observations;
  const double ext = config_.costmap_extent_m;
  Costmap costmap = Costmap::Covering(sensor_W - Eigen::Vector2d(ext, ext),
                                      sensor_W + Eigen::Vector2d(ext, ext), config_.costmap_resolution_m);
  Costmap personal = Costmap::Covering(sensor_W - Eigen::Vector2d(ext, ext),
                                       sensor_W + Eigen::Vector2d(ext, ext), config_.costmap_resolution_m);
  for (size_t g = 0; g < clusters.clusters.size(); ++g) {
    const FlowCluster& c = clusters.clusters[g];
    std::vector<Eigen::Vector2d> points;
    for (int i : c.members) points.push_back(vectors[i].q_m);
    observations.push_back({c.centroid_m, c.velocity_mps, points});
    GroupRegion region;
    region.group = static_cast<int>(g);
    if (auto poly = BuildOcclusionPolygon(points, sensor_W, yaw, config_.polygon)) {
      region.polygon_W = poly->polygon_m;
      costmap.FillPolygon(poly->polygon_m, Costmap::kLethal);  // Alg. 2: lethal cells
    }
    const GroupPersonalSpace space =
        BuildGroupPersonalSpaceFromPoints(points, c.velocity_mps, config_.personal_space);
    RasterizePersonalSpace(space, config_.personal_space, &personal);  // Ch. 5: a cost layer
    region.levels = space.levels;
    region.personal_space_W = space.hulls_m;
    own.regions.push_back(std::move(region));
    perception::Group group;
    group.centroid_W = c.centroid_m;
    group.velocity_W = c.velocity_mps;
    for (const Eigen::Vector2d& person : space.individuals_m) {
      perception::Detection det;
      det.p_W = person;
      det.v_W = c.velocity_mps;
      det.points = static_cast<int>(c.members.size());
      group.members.push_back(static_cast<int>(out.detections.size()));
      out.detections.push_back(det);
    }
    out.groups.push_back(std::move(group));
  }
  costmap.MaxWith(personal);
  own.costmap = std::move(costmap);
  out.stage_ms["regions"] = sw.Lap();

  // Splits and merges across frames.
  const GroupTrackerUpdate tracked = tracker_.Update(current.t_s, observations);
  for (size_t g = 0; g < out.groups.size(); ++g) out.groups[g].id = tracked.ids[g];
  for (const GroupEvent& e : tracked.events)
    if (std::optional<perception::GroupChange> change = AsGroupChange(e))
      pending_changes_.push_back(std::move(*change));
  // Confirm the changes whose resulting groups have all lasted change_persistence_s; drop those
  // where one of them has ended before.
  const std::set<int> alive(tracked.ids.begin(), tracked.ids.end());
  std::vector<perception::GroupChange> still_pending;
  for (const perception::GroupChange& e : pending_changes_) {
    const bool all_alive = std::all_of(e.to_ids.begin(), e.to_ids.end(),
                                       [&](int id) { return alive.count(id) > 0; });
    if (!all_alive) continue;
    if (current.t_s - e.t_s + 1e-9 < config_.change_persistence_s) {
      still_pending.push_back(e);
      continue;
    }
    out.group_changes.push_back(e);
  }
  pending_changes_ = std::move(still_pending);
  for (size_t i = 0; i < samples.size(); ++i) samples[i].group = clusters.labels[i];
  own.flow = std::move(samples);
  out.stage_ms["track"] = sw.Lap();

  previous_grey_ = grey;
  previous_lab_ = lab;
  previous_index_ = current.index;
  return out;
}

}  // namespace crowdbench::perception::crowd_flow

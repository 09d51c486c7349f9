#include "perception/crowd_flow/flow_method.h"

#include <array>
#include <string_view>
#include <utility>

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

// The finite points of the frame's cloud: the ground plane's input (Sec. 3.1).
pcl::PointCloud<pcl::PointXYZ> FinitePoints(const render::SensorFrame& f) {
  pcl::PointCloud<pcl::PointXYZ> xyz;
  xyz.reserve(f.cloud->size());
  for (const auto& p : f.cloud->points)
    if (std::isfinite(p.z)) xyz.push_back({p.x, p.y, p.z});
  return xyz;
}

// A frame pair's flow vectors on the floor: DBSCAN's input and, index for index, the samples
// the method reports.
struct FloorVectors {
  std::vector<FlowVector> vectors;
  std::vector<FlowSample> samples;
};

// Alg. 1, Sec. 3.2: the flow at every step_px-th row and column lifted to 3D (start from the
// previous frame, end from the current, invalid depth filled by L*a*b*), points above the robot,
// on the floor or out of range dropped, both ends projected on the plane, in world x, y.
FloorVectors SampleFloorVectors(const render::SensorFrame& previous, const cv::Mat& previous_lab,
                                const render::SensorFrame& current, const cv::Mat& lab,
                                const cv::Mat& flow, const Eigen::Vector4d& plane_C,
                                const CrowdFlowConfig& config) {
  const Eigen::Vector3d n_C = plane_C.head<3>();
  const double d_C = plane_C[3];
  const int step = config.step_px, k = config.lab_fill_radius_px;
  const int w = current.bgr.cols, h = current.bgr.rows;
  auto on_floor = [&](const Eigen::Vector3d& p_C, const Eigen::Isometry3d& X_WC,
                      Eigen::Vector2d* xy) {
    const double height = n_C.dot(p_C) + d_C;
    if (height > config.robot_height_m || height < config.min_height_m) return false;
    if (p_C.z() > config.max_range_m) return false;
    const Eigen::Vector3d on_plane = p_C - height * n_C;
    *xy = (X_WC * on_plane).head<2>();
    return true;
  };
  FloorVectors out;
  for (int v = step / 2; v < h; v += step) {
    const cv::Vec2f* f = flow.ptr<cv::Vec2f>(v);
    for (int u = step / 2; u < w; u += step) {
      const float qu = u + f[u][0], qv = v + f[u][1];
      const int qi = static_cast<int>(std::lround(qu)), qj = static_cast<int>(std::lround(qv));
      if (qi < 0 || qj < 0 || qi >= w || qj >= h) continue;
      Eigen::Vector3d p_C, q_C;
      if (!PointAt(previous, previous_lab, u, v, k, &p_C)) continue;
      if (!PointAt(current, lab, qi, qj, k, &q_C)) continue;
      Eigen::Vector2d p_W, q_W;
      if (!on_floor(p_C, previous.X_WC, &p_W) || !on_floor(q_C, current.X_WC, &q_W)) continue;
      out.vectors.push_back({p_W, q_W});
      FlowSample s;
      s.start_px = {static_cast<float>(u), static_cast<float>(v)};
      s.end_px = {qu, qv};
      s.start_W = p_W;
      s.end_W = q_W;
      out.samples.push_back(s);
    }
  }
  return out;
}

// Where the sensor stands on the floor and where it looks: the viewpoint of Alg. 2.
struct Viewpoint {
  Eigen::Vector2d sensor_W;
  double yaw_rad;
};

// One group's floor regions and people: the occlusion polygon (Alg. 2, Ch. 4), lethal in
// `costmap`; the group personal space (Ch. 5), a cost layer in `personal`; one detection per
// individual, with the group's velocity.
void DescribeGroup(int g, const FlowCluster& c, const std::vector<Eigen::Vector2d>& points,
                   const Viewpoint& view, const CrowdFlowConfig& config, Costmap* costmap,
                   Costmap* personal, perception::PerceptionOutput* out, CrowdFlowOutput* own) {
  GroupRegion region;
  region.group = g;
  if (auto poly = BuildOcclusionPolygon(points, view.sensor_W, view.yaw_rad, config.polygon)) {
    region.polygon_W = poly->polygon_m;
    costmap->FillPolygon(poly->polygon_m, Costmap::kLethal);  // Alg. 2: lethal cells
  }
  const GroupPersonalSpace space =
      BuildGroupPersonalSpaceFromPoints(points, c.velocity_mps, config.personal_space);
  RasterizePersonalSpace(space, config.personal_space, personal);  // Ch. 5: a cost layer
  region.levels = space.levels;
  region.personal_space_W = space.hulls_m;
  own->regions.push_back(std::move(region));
  perception::Group group;
  group.centroid_W = c.centroid_m;
  group.velocity_W = c.velocity_mps;
  for (const Eigen::Vector2d& person : space.individuals_m) {
    perception::Detection det;
    det.p_W = person;
    det.v_W = c.velocity_mps;
    det.points = static_cast<int>(c.members.size());
    group.members.push_back(static_cast<int>(out->detections.size()));
    out->detections.push_back(det);
  }
  out->groups.push_back(std::move(group));
}

// Every group of `clusters` described (DescribeGroup), the polygons and personal spaces
// combined into one costmap costmap_extent_m around the sensor; the groups as the tracker
// observes them.
std::vector<GroupObservation> DescribeGroups(const DbscanResult& clusters,
                                             const std::vector<FlowVector>& vectors,
                                             const Eigen::Isometry3d& X_WC,
                                             const CrowdFlowConfig& config,
                                             perception::PerceptionOutput* out,
                                             CrowdFlowOutput* own) {
  const Eigen::Vector3d axis_W = X_WC.linear().col(2);
  const Viewpoint view{X_WC.translation().head<2>(), std::atan2(axis_W.y(), axis_W.x())};
  const Eigen::Vector2d ext(config.costmap_extent_m, config.costmap_extent_m);
  Costmap costmap = Costmap::Covering(view.sensor_W - ext, view.sensor_W + ext,
                                      config.costmap_resolution_m);
  Costmap personal = Costmap::Covering(view.sensor_W - ext, view.sensor_W + ext,
                                       config.costmap_resolution_m);
  std::vector<GroupObservation> observations;
  for (size_t g = 0; g < clusters.clusters.size(); ++g) {
    const FlowCluster& c = clusters.clusters[g];
    std::vector<Eigen::Vector2d> points;
    for (int i : c.members) points.push_back(vectors[i].q_m);
    observations.push_back({c.centroid_m, c.velocity_mps, points});
    DescribeGroup(static_cast<int>(g), c, points, view, config, &costmap, &personal, out, own);
  }
  costmap.MaxWith(personal);
  own->costmap = std::move(costmap);
  return observations;
}

}  // namespace

namespace {
constexpr std::array<std::pair<std::string_view, FlowAlgorithm>, 2> kFlowAlgorithms{{
    {"dis", FlowAlgorithm::kDis}, {"farneback", FlowAlgorithm::kFarneback}}};
/// Costmap cells across, at most (a 4000 × 4000 grid is 16 MB).
constexpr double kMaxCostmapCells = 4000;
}  // namespace

void CrowdFlowConfig::Serialize(config::Archive& a) {
  using config::Closed;
  using config::OpenClosed;
  config::VisitEnum<FlowAlgorithm>(a, {"flow", "dense optical flow: OpenCV's DIS (fast) or the paper's Farneback"},
                                   &flow, kFlowAlgorithms);
  a.Visit({"step_px", "every n-th row and column sampled (Alg. 1; Fig. 8)"}, &step_px,
          config::IntRange{1, 64});
  a.Visit({"lab_fill_radius_px", "k of the L*a*b* fill of invalid depth (Sec. 3.2)"},
          &lab_fill_radius_px, config::IntRange{1, 15});
  a.Visit({"robot_height_m", "points higher up are removed (Alg. 1)"}, &robot_height_m,
          OpenClosed(0, 3));
  a.Visit({"min_height_m", "points nearer the floor are removed"}, &min_height_m, Closed(0, 1));
  a.Visit({"max_range_m", "farther points are left out"}, &max_range_m, OpenClosed(0, 20));
  dbscan.Serialize(a);
  polygon.Serialize(a);
  a.Visit({"change_persistence_s", "a split or merge is reported once its groups have lasted this long"},
          &change_persistence_s, Closed(0, 60));
  a.Visit({"costmap_resolution_m", "costmap cell"}, &costmap_resolution_m, Closed(0.01, 1));
  a.Visit({"costmap_extent_m", "costmap reach on each side of the sensor"}, &costmap_extent_m,
          OpenClosed(0, 40));
  a.CheckLess("min_height_m", min_height_m, "robot_height_m", robot_height_m);
  a.Check(costmap_extent_m / costmap_resolution_m <= kMaxCostmapCells, "costmap_resolution_m",
          "gives more than " + config::Num(kMaxCostmapCells) + " cells across costmap_extent_m");
}

void CrowdFlowConfig::Validate() const {
  config::ValidateOrThrow(*this);
  ground.Validate();
  personal_space.Validate();
  tracker.Validate();
}

MethodInfo Info() {
  return Describe<CrowdFlowMethod, CrowdFlowConfig>(
      std::string(kMethodName),
      "seed 000: groups of coherent optical flow, occlusion polygons and personal space",
      {.reports_groups = true, .needs_previous_frame = true, .image_boxes = false});
}

CrowdFlowMethod::CrowdFlowMethod(const CrowdFlowConfig& config)
    : config_(config), ground_(config.ground), tracker_(config.tracker) {
  config_.Validate();
  if (config_.flow == FlowAlgorithm::kDis)
    dis_ = cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_FAST);
}

// Process, step by step (seed 000, Alg. 1): ground plane (Sec. 3.1), colour conversions, dense
// flow, floor vectors (Sec. 3.2), DBSCAN (Sec. 3.3), per group the occlusion polygon (Ch. 4) and
// personal space (Ch. 5), tracking for splits and merges. The first frame, and frames without a
// ground plane yet, only keep their images for the next.
perception::PerceptionOutput CrowdFlowMethod::Process(const render::SensorFrame& current,
                                                      const render::SensorFrame* previous) {
  perception::PerceptionOutput out;
  CrowdFlowOutput& own = out.extension.emplace<CrowdFlowOutput>();
  Stopwatch sw;
  // Ground plane (Sec. 3.1): from the current cloud, averaged over the first valid estimates.
  const std::optional<Eigen::Vector4d> plane =
      ground_.Update(FinitePoints(current), ground_plane::UpInCamera(current.X_WC));
  if (plane) out.ground_C = *plane;
  out.health.ground_plane = plane.has_value();
  out.stage_ms["ground"] = sw.Lap();

  cv::Mat grey;
  cv::cvtColor(current.bgr, grey, cv::COLOR_BGR2GRAY);
  cv::Mat lab = BgrToLab(current.bgr);
  out.stage_ms["lab"] = sw.Lap();
  const bool have_previous = previous && previous->index == previous_index_ && !previous_grey_.empty();
  if (have_previous && plane) {
    const cv::Mat flow = DenseFlow(grey);
    out.stage_ms["flow"] = sw.Lap();
    FloorVectors sampled =
        SampleFloorVectors(*previous, previous_lab_, current, lab, flow, *plane, config_);
    out.counts["flow_vectors"] = static_cast<int>(sampled.vectors.size());
    out.stage_ms["vectors"] = sw.Lap();

    // Groups of coherent motion (Sec. 3.3).
    const double dt_s = std::max(1e-3, current.t_s - previous->t_s);
    const DbscanResult clusters = Dbscan(sampled.vectors, dt_s, config_.dbscan);
    out.counts["groups"] = static_cast<int>(clusters.clusters.size());
    out.stage_ms["dbscan"] = sw.Lap();

    const std::vector<GroupObservation> observations =
        DescribeGroups(clusters, sampled.vectors, current.X_WC, config_, &out, &own);
    out.stage_ms["regions"] = sw.Lap();

    ReportChanges(tracker_.Update(current.t_s, observations), current.t_s, &out);
    for (size_t i = 0; i < sampled.samples.size(); ++i)
      sampled.samples[i].group = clusters.labels[i];
    own.flow = std::move(sampled.samples);
    out.stage_ms["track"] = sw.Lap();
  }
  previous_grey_ = grey;
  previous_lab_ = lab;
  previous_index_ = current.index;
  out.health.points_used = out.counts.count("flow_vectors") ? out.counts.at("flow_vectors") : 0;
  if (!have_previous) out.health.why_nothing = "first frame (flow needs two)";
  else if (!plane) out.health.why_nothing = "no ground plane yet";
  else if (out.health.points_used == 0) out.health.why_nothing = "no flow vector on the floor";
  else if (out.groups.empty()) out.health.why_nothing = "no group of coherent motion";
  return out;
}

cv::Mat CrowdFlowMethod::DenseFlow(const cv::Mat& grey) {
  cv::Mat flow;
  if (config_.flow == FlowAlgorithm::kDis) {
    dis_->calc(previous_grey_, grey, flow);
  } else {
    // Farnebäck with OpenCV's usual parameters: pyramid 0.5 × 3 levels, window 15, 3 iterations,
    // polynomial neighbourhood 5 with σ 1.2.
    cv::calcOpticalFlowFarneback(previous_grey_, grey, flow, 0.5, 3, 15, 3, 5, 1.2, 0);
  }
  return flow;
}

void CrowdFlowMethod::ReportChanges(const GroupTrackerUpdate& tracked, double t_s,
                                    perception::PerceptionOutput* out) {
  for (size_t g = 0; g < out->groups.size(); ++g) out->groups[g].id = tracked.ids[g];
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
    if (t_s - e.t_s + 1e-9 < config_.change_persistence_s) {
      still_pending.push_back(e);
      continue;
    }
    out->group_changes.push_back(e);
  }
  pending_changes_ = std::move(still_pending);
}

}  // namespace crowdbench::perception::crowd_flow

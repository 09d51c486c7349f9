#include "perception/head_detector/extraction.h"

#include <pcl/features/normal_3d.h>
#include <pcl/features/vfh.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/search/brute_force.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "common/parallel.h"
#include "common/stopwatch.h"
#include "perception/euclidean_clusters/euclidean_clusters.h"

namespace crowdbench::perception::head_detector {

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

constexpr double kDeg = 180.0 / M_PI;

// Keeps the points (and their indices) for which keep(p_A) holds.
template <typename Keep>
void KeepIf(Section* s, Keep keep) {
  size_t n = 0;
  for (size_t i = 0; i < s->p_A.size(); ++i) {
    if (!keep(s->p_A[i])) continue;
    s->p_A[n] = s->p_A[i];
    s->index[n] = s->index[i];
    ++n;
  }
  s->p_A.resize(n);
  s->index.resize(n);
}

// One crop of Sec. III-E.
enum class CropKind { kWidth, kFromCentroid, kFromTop };
struct Crop {
  CropKind kind;
  double size_m;
};

// The paper's order: shoulder breadth and upper body "consecutively", head width, then the two
// height crops ("the former … from centroid to 0.45 m", "the latter … from the top most point").
std::array<Crop, 5> Crops(const ExtractionConfig& c) {
  return {{{CropKind::kWidth, c.shoulder_width_m},
           {CropKind::kFromCentroid, c.upper_body_height_m},
           {CropKind::kWidth, c.head_width_m},
           {CropKind::kFromCentroid, c.head_crop_height_m},
           {CropKind::kFromTop, c.head_height_m}}};
}

void Apply(const Crop& crop, Section* s) {
  switch (crop.kind) {
    case CropKind::kWidth: return CropWidth(s, crop.size_m);
    case CropKind::kFromCentroid: return CropHeightFromCentroid(s, crop.size_m);
    case CropKind::kFromTop: return CropHeightFromTop(s, crop.size_m);
  }
}

// Sec. III-B: the plane, and the points more than its band above it.
Cloud AboveGround(const Cloud& down, const Eigen::Vector3d& up_C, const ExtractionConfig& config,
                  const std::optional<Eigen::Vector4d>& fallback, Extraction* out) {
  const auto fitted = ground_plane::FitGroundPlane(down, up_C, config.ground);
  out->ground_fitted = fitted.has_value();
  out->ground_C = fitted ? std::optional(fitted->coefficients_C) : fallback;
  if (!out->ground_C) return down;
  const Eigen::Vector4d plane = *out->ground_C;
  Cloud above;
  above.reserve(down.size());
  for (const auto& p : down.points) {
    const double h = plane.head<3>().dot(Eigen::Vector3d(p.x, p.y, p.z)) + plane[3];
    if (h > config.ground.distance_threshold_m) above.push_back(p);
  }
  return above;
}

// A slice as a section in L (identity alignment).
Section SliceSection(const std::vector<Eigen::Vector3d>& p_L, const std::vector<int>& slice) {
  Section s;
  s.index = slice;
  s.p_A.reserve(slice.size());
  for (int i : slice) s.p_A.push_back(p_L[i]);
  return s;
}

// A section's points in the camera frame, and their box on the floor (L's x, y).
Cloud SectionCloud(const Cloud& above, const Section& s, const std::vector<Eigen::Vector3d>& p_L,
                   Eigen::AlignedBox2d* floor_box_L) {
  Cloud points;
  points.reserve(s.index.size());
  floor_box_L->setEmpty();
  for (int i : s.index) {
    points.push_back(above.points[i]);
    floor_box_L->extend(p_L[i].head<2>());
  }
  return points;
}

Eigen::Vector3d Mean(const Cloud& c) {
  Eigen::Vector3d sum(0, 0, 0);
  for (const auto& p : c.points) sum += Eigen::Vector3d(p.x, p.y, p.z);
  return sum / std::max<size_t>(c.size(), 1);
}

// A slice that became a head section, before its descriptor.
struct SlicedSection {
  Section section;
  SectionSizes sizes;
  int cluster, slice, cluster_points;
};

}  // namespace

void ExtractionConfig::Serialize(config::Archive& a) {
  using config::Closed;
  using config::OpenClosed;
  a.Visit({"max_range_m", "points farther away are dropped"}, &max_range_m, OpenClosed(0, 20));
  a.Visit({"voxel_m", "voxel grid leaf (Sec. III-A)"}, &voxel_m, Closed(0.01, 0.5));
  config::VisitStruct(a, {"ground", "the RANSAC ground plane, removed with its band (Sec. III-B)"},
                      &ground);
  a.Visit({"cluster_tolerance_m", "Euclidean clustering distance (Sec. III-C)"},
          &cluster_tolerance_m, OpenClosed(0, 1));
  a.Visit({"slice_width_m", "width of a cluster's vertical slices (Sec. III-D)"}, &slice_width_m,
          OpenClosed(0, 5));
  a.Visit({"slice_overlap_m", "overlap of consecutive slices (Sec. III-D)"}, &slice_overlap_m,
          Closed(0, 5));
  a.Visit({"shoulder_width_m", "first width crop: shoulder breadth (Sec. III-E)"},
          &shoulder_width_m, OpenClosed(0, 3));
  a.Visit({"upper_body_height_m", "height kept above the centroid: upper body (Sec. III-E)"},
          &upper_body_height_m, OpenClosed(0, 3));
  a.Visit({"head_width_m", "second width crop: head width (Sec. III-E)"}, &head_width_m,
          OpenClosed(0, 3));
  a.Visit({"head_crop_height_m", "height then kept above the centroid (Sec. III-E)"},
          &head_crop_height_m, OpenClosed(0, 3));
  a.Visit({"head_height_m", "height kept below the top-most point: the head (Sec. III-E)"},
          &head_height_m, OpenClosed(0, 3));
  a.Visit({"min_section_points", "a section with fewer points after any step is dropped"},
          &min_section_points, config::IntRange{3, 100000});
  a.Visit({"normal_radius_m", "neighbourhood of the normals for VFH (Sec. III-F)"},
          &normal_radius_m, OpenClosed(0, 1));
  a.Visit({"threads", "threads of the voxel grid, sections and VFH (results do not depend on it)"},
          &threads, config::IntRange{1, 64});
  a.CheckLess("slice_overlap_m", slice_overlap_m, "slice_width_m", slice_width_m);
  // PCL's VoxelGrid returns its input unfiltered when the voxel count overflows int32
  // (facts.md): a view of max_range_m spans at most 2 R × 2 R × R.
  a.Check(4 * std::pow(max_range_m / voxel_m, 3) < 2.0e9, "max_range_m",
          "too large for voxel_m " + config::Num(voxel_m) + ": the voxel count would overflow");
}

// A cloud of valid points only (HeadDetector's) is used as it is: a fresh copy of a 640 × 480
// cloud costs more in page faults than in copying.
Cloud ValidVoxels(const Cloud& cloud_C, const ExtractionConfig& config, int* valid_points) {
  const float max_range = static_cast<float>(config.max_range_m);
  auto valid_point = [&](const pcl::PointXYZ& p) {
    return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && p.z <= max_range;
  };
  Cloud::ConstPtr valid;
  if (std::all_of(cloud_C.begin(), cloud_C.end(), valid_point)) {
    valid = Cloud::ConstPtr(&cloud_C, [](const Cloud*) {});  // not owned
  } else {
    auto copy = std::make_shared<Cloud>();
    copy->reserve(cloud_C.size());
    for (const auto& p : cloud_C.points)
      if (valid_point(p)) copy->push_back(p);
    valid = copy;
  }
  if (valid_points) *valid_points = static_cast<int>(valid->size());
  // Two halves split at x = 0, a voxel boundary (voxels are floor(x / leaf)), filtered on up to
  // two threads: the same voxels as one pass, left half first whatever the thread count.
  const size_t left = std::count_if(valid->begin(), valid->end(), [](const auto& p) { return p.x < 0; });
  std::array<pcl::Indices, 2> half;
  half[0].reserve(left);
  half[1].reserve(valid->size() - left);
  for (size_t i = 0; i < valid->size(); ++i)
    half[valid->points[i].x < 0 ? 0 : 1].push_back(static_cast<pcl::index_t>(i));
  std::array<Cloud, 2> down_half;
  ParallelChunks(2, config.threads, [&](int, int begin, int end) {
    for (int h = begin; h < end; ++h) {
      if (half[h].empty()) continue;
      pcl::VoxelGrid<pcl::PointXYZ> voxel;
      const float leaf = static_cast<float>(config.voxel_m);
      voxel.setLeafSize(leaf, leaf, leaf);
      voxel.setDownsampleAllData(false);  // x, y, z only: the same centroids
      voxel.setInputCloud(valid);
      voxel.setIndices(std::make_shared<pcl::Indices>(std::move(half[h])));
      voxel.filter(down_half[h]);
    }
  }, 1);
  Cloud down = std::move(down_half[0]);
  down += down_half[1];
  return down;
}

Eigen::Matrix3d LevelFromCamera(const Eigen::Vector3d& up_C) {
  const Eigen::Vector3d u = up_C.normalized();
  Eigen::Vector3d l = Eigen::Vector3d::UnitX() - u.x() * u;  // the camera's x, made horizontal
  if (l.norm() < 1e-3) {  // the camera rolled by 90°: right of its forward axis instead
    const Eigen::Vector3d f = Eigen::Vector3d::UnitZ() - u.z() * u;
    l = f.cross(u);
  }
  l.normalize();
  Eigen::Matrix3d R_LC;
  R_LC.row(0) = l.transpose();
  R_LC.row(1) = u.cross(l).transpose();  // forward along the floor
  R_LC.row(2) = u.transpose();
  return R_LC;
}

Eigen::Vector3d Section::Centroid() const {
  Eigen::Vector3d sum(0, 0, 0);
  for (const auto& p : p_A) sum += p;
  return p_A.empty() ? sum : Eigen::Vector3d(sum / static_cast<double>(p_A.size()));
}

double AlignPrincipalAxis(Section* s) {
  const size_t n = s->p_A.size();
  if (n < 3) return 0;
  const Eigen::Vector3d c = s->Centroid();  // Eq. 1
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : s->p_A) cov.noalias() += (p - c) * (p - c).transpose();
  cov /= static_cast<double>(n);  // Eq. 2
  // Eq. 3: eigenvalues in increasing order, so column 2 is v3 (the largest).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d v3 = eig.eigenvectors().col(2).normalized();
  if (v3.z() < 0) v3 = -v3;  // from the lower body towards the head
  const Eigen::Vector3d e = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d r = v3.cross(e);                            // Eq. 4
  const double theta = std::acos(std::clamp(v3.dot(e), -1.0, 1.0));  // Eq. 5
  if (r.norm() < 1e-12) return 0;
  // Rotation about the centroid: p' = c + R (p − c).
  const Eigen::Isometry3d T = Eigen::Translation3d(c) * Eigen::AngleAxisd(theta, r.normalized()) *
                              Eigen::Translation3d(-c);
  for (auto& p : s->p_A) p = T * p;
  s->X_AL = T * s->X_AL;
  return theta * kDeg;
}

Eigen::Vector3d AxisL(const Section& s) {
  return s.X_AL.linear().transpose() * Eigen::Vector3d::UnitZ();
}

void CropWidth(Section* s, double width_m) {
  const double x = s->Centroid().x(), half = width_m / 2;
  KeepIf(s, [&](const Eigen::Vector3d& p) { return std::abs(p.x() - x) <= half; });
}

void CropHeightFromCentroid(Section* s, double height_m) {
  const double z = s->Centroid().z();
  KeepIf(s, [&](const Eigen::Vector3d& p) { return p.z() >= z && p.z() <= z + height_m; });
}

void CropHeightFromTop(Section* s, double height_m) {
  double top = -std::numeric_limits<double>::infinity();
  for (const auto& p : s->p_A) top = std::max(top, p.z());
  KeepIf(s, [&](const Eigen::Vector3d& p) { return p.z() >= top - height_m; });
}

std::optional<Section> ExtractHeadSection(Section s, const ExtractionConfig& config,
                                          SectionSizes* sizes) {
  const size_t min_points = static_cast<size_t>(config.min_section_points);
  SectionSizes found;
  found.slice = static_cast<int>(s.p_A.size());
  if (s.p_A.size() < min_points) return std::nullopt;
  // "After every cropping operation, we need to apply PCA again and rotate the cropped cluster
  // again to keep the head at the top part in upright position" (III-E).
  AlignPrincipalAxis(&s);
  const std::array<Crop, 5> crops = Crops(config);
  for (size_t i = 0; i < crops.size(); ++i) {
    Apply(crops[i], &s);
    if (s.p_A.size() < min_points) return std::nullopt;
    if (i == 1) found.upper_body = static_cast<int>(s.p_A.size());
    AlignPrincipalAxis(&s);
  }
  found.head = static_cast<int>(s.p_A.size());
  if (sizes) *sizes = found;
  return s;
}

std::vector<std::vector<int>> SliceCluster(const std::vector<Eigen::Vector3d>& p_L,
                                           const std::vector<int>& cluster, double width_m,
                                           double overlap_m) {
  if (cluster.empty()) return {};
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int i : cluster) lo = std::min(lo, p_L[i].x()), hi = std::max(hi, p_L[i].x());
  // "next slice starts at a fixed distance before the end of the previous one"
  const double step = width_m - overlap_m;
  std::vector<std::vector<int>> slices;
  for (int k = 0;; ++k) {
    const double start = lo + k * step, end = start + width_m;
    slices.emplace_back();
    for (int i : cluster) {
      if (p_L[i].x() >= start && p_L[i].x() <= end) slices.back().push_back(i);
    }
    if (end >= hi) break;
  }
  return slices;
}

std::optional<Descriptor> ComputeVfh(const Cloud& points_C, double normal_radius_m,
                                     const Eigen::Vector3f& viewpoint_C) {
  if (points_C.size() < 3) return std::nullopt;
  auto cloud = points_C.makeShared();
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  // A section holds a few hundred points: a linear scan per point beats building a KD-tree.
  ne.setSearchMethod(std::make_shared<pcl::search::BruteForce<pcl::PointXYZ>>());
  ne.setRadiusSearch(normal_radius_m);
  ne.setViewPoint(viewpoint_C.x(), viewpoint_C.y(), viewpoint_C.z());  // normals face the camera
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  // VFH's viewpoint component bins every normal without a finiteness check (a NaN lands in the
  // last bin): points without a normal are left out, so the normals left hold no NaN (is_dense).
  auto kept = std::make_shared<Cloud>();
  auto kept_normals = std::make_shared<pcl::PointCloud<pcl::Normal>>();
  for (size_t i = 0; i < normals.size(); ++i) {
    const auto& n = normals.points[i];
    if (!std::isfinite(n.normal_x) || !std::isfinite(n.normal_y) || !std::isfinite(n.normal_z))
      continue;
    kept->push_back(cloud->points[i]);
    kept_normals->push_back(n);
  }
  if (kept->size() < 3) return std::nullopt;
  kept_normals->is_dense = true;
  pcl::VFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> vfh;
  vfh.setInputCloud(kept);
  vfh.setInputNormals(kept_normals);
  // One signature for the whole section: the search is not used, only set up.
  vfh.setSearchMethod(std::make_shared<pcl::search::BruteForce<pcl::PointXYZ>>());
  vfh.setViewPoint(viewpoint_C.x(), viewpoint_C.y(), viewpoint_C.z());
  vfh.setFillSizeComponent(true);  // else its 45 bins stay zero
  pcl::PointCloud<pcl::VFHSignature308> signature;
  vfh.compute(signature);
  if (signature.size() != 1) return std::nullopt;
  Descriptor d;
  std::copy(std::begin(signature[0].histogram), std::end(signature[0].histogram), d.begin());
  return d;
}

namespace {

// Sec. III-D: every slice of every cluster big enough for a section, in L.
std::vector<SlicedSection> SliceClusters(const std::vector<Eigen::Vector3d>& p_L,
                                         const std::vector<std::vector<int>>& clusters,
                                         const ExtractionConfig& config) {
  std::vector<SlicedSection> slices;
  for (size_t c = 0; c < clusters.size(); ++c) {
    if (clusters[c].size() < static_cast<size_t>(config.min_section_points)) continue;
    const auto cut = SliceCluster(p_L, clusters[c], config.slice_width_m, config.slice_overlap_m);
    for (size_t k = 0; k < cut.size(); ++k)
      slices.push_back({SliceSection(p_L, cut[k]), {}, static_cast<int>(c), static_cast<int>(k),
                        static_cast<int>(clusters[c].size())});
  }
  return slices;
}

// Sec. III-E on every slice, on `threads` threads: the slices that keep a head section.
std::vector<SlicedSection> HeadSections(std::vector<SlicedSection> slices,
                                        const ExtractionConfig& config) {
  std::vector<char> kept(slices.size(), 0);
  ParallelChunks(static_cast<int>(slices.size()), config.threads, [&](int, int begin, int end) {
    for (int i = begin; i < end; ++i) {
      auto head = ExtractHeadSection(std::move(slices[i].section), config, &slices[i].sizes);
      if (!head) continue;
      slices[i].section = std::move(*head);
      kept[i] = 1;
    }
  }, 4);
  std::vector<SlicedSection> sections;
  for (size_t i = 0; i < slices.size(); ++i)
    if (kept[i]) sections.push_back(std::move(slices[i]));
  return sections;
}

// Sec. III-F: each section's candidate, on `threads` threads (none when VFH has too few normals).
std::vector<HeadCandidate> Describe(const std::vector<SlicedSection>& sections, const Cloud& above,
                                    const std::vector<Eigen::Vector3d>& p_L,
                                    const Eigen::Matrix3d& R_LC, const ExtractionConfig& config) {
  const Eigen::Vector3d up_C = R_LC.row(2).transpose();
  std::vector<std::optional<HeadCandidate>> found(sections.size());
  ParallelChunks(static_cast<int>(sections.size()), config.threads, [&](int, int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const SlicedSection& s = sections[i];
      HeadCandidate h;
      const Cloud points = SectionCloud(above, s.section, p_L, &h.floor_box_L);
      for (const Eigen::Vector3d& p : s.section.p_A) h.box_A.extend(p);
      h.X_CA = Eigen::Isometry3d(Eigen::Matrix3d(R_LC.transpose())) * s.section.X_AL.inverse();
      const auto vfh = ComputeVfh(points, config.normal_radius_m);
      if (!vfh) continue;
      h.vfh = *vfh;
      h.head_C = Mean(points);
      h.axis_C = R_LC.transpose() * AxisL(s.section);
      h.tilt_deg = std::acos(std::clamp(h.axis_C.dot(up_C), -1.0, 1.0)) * kDeg;
      h.cluster = s.cluster;
      h.slice = s.slice;
      h.cluster_points = s.cluster_points;
      h.sizes = s.sizes;
      found[i] = std::move(h);
    }
  }, 4);
  std::vector<HeadCandidate> out;
  for (auto& h : found)
    if (h) out.push_back(std::move(*h));
  return out;
}

}  // namespace

Extraction ExtractHeadCandidates(const Cloud& cloud_C, const Eigen::Vector3d& up_C,
                                 const ExtractionConfig& config,
                                 const std::optional<Eigen::Vector4d>& fallback_ground_C) {
  Extraction out;
  Stopwatch sw;
  int valid_points = 0;
  const Cloud down = ValidVoxels(cloud_C, config, &valid_points);  // III-A
  out.counts["points_valid"] = valid_points;
  out.counts["points_voxel"] = static_cast<int>(down.size());
  out.stage_ms["voxel"] = sw.Lap();
  const Cloud above = AboveGround(down, up_C, config, fallback_ground_C, &out);  // III-B
  out.counts["points_above_floor"] = static_cast<int>(above.size());
  out.stage_ms["ground"] = sw.Lap();
  const std::vector<std::vector<int>> clusters =
      euclidean_clusters::GridEuclideanClusters(above, config.cluster_tolerance_m);  // III-C
  out.counts["clusters"] = static_cast<int>(clusters.size());
  out.stage_ms["clusters"] = sw.Lap();
  const Eigen::Matrix3d R_LC = LevelFromCamera(up_C);
  std::vector<Eigen::Vector3d> p_L(above.size());
  for (size_t i = 0; i < above.size(); ++i)
    p_L[i] = R_LC * Eigen::Vector3d(above.points[i].x, above.points[i].y, above.points[i].z);
  std::vector<SlicedSection> slices = SliceClusters(p_L, clusters, config);  // III-D
  out.counts["slices"] = static_cast<int>(slices.size());
  out.stage_ms["slices"] = sw.Lap();
  const std::vector<SlicedSection> sections = HeadSections(std::move(slices), config);  // III-E
  out.counts["sections"] = static_cast<int>(sections.size());
  out.stage_ms["pca"] = sw.Lap();
  out.candidates = Describe(sections, above, p_L, R_LC, config);  // III-F
  out.counts["candidates"] = static_cast<int>(out.candidates.size());
  out.stage_ms["vfh"] = sw.Lap();
  return out;
}

std::vector<LabelledDescriptor> CutTrainingSamples(const Cloud& cloud_C,
                                                   const Eigen::Vector3d& up_C,
                                                   const std::vector<Eigen::Vector3d>& true_heads_C,
                                                   const ExtractionConfig& config,
                                                   double match_m) {
  std::vector<LabelledDescriptor> samples;
  for (const HeadCandidate& h : ExtractHeadCandidates(cloud_C, up_C, config).candidates) {
    bool head = false;
    for (const Eigen::Vector3d& t : true_heads_C) head = head || (h.head_C - t).norm() <= match_m;
    samples.push_back({h.vfh, head ? +1 : -1, h.head_C});
  }
  return samples;
}

}  // namespace crowdbench::perception::head_detector

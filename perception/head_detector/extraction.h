#pragma once
// Head candidates of seed 002 (Hacinecipoglu, Konukseven & Koku, "Pose Invariant People
// Detection in Point Clouds for Mobile Robots", Sec. III-A–F), the paper's numbers as defaults:
//   A. the valid points (within max_range_m) through a 0.03 m voxel grid;
//   B. the RANSAC ground plane and every point within 0.1 m of it (or below it) removed;
//   C. Euclidean clusters, 0.06 m = twice the voxel (euclidean_clusters::GridEuclideanClusters);
//   D. each cluster cut into vertical slices 0.6 m wide, from its left-most point to the right,
//      each starting 0.2 m before the end of the one before (a sliding window): every slice is a
//      sub-cluster;
//   E. per slice, the head section: the slice rotated about its centroid until its principal
//      axis (largest eigenvalue of the covariance, Eq. 1–3) is vertical (Eq. 4–5), then five
//      crops, each followed by another such alignment — shoulder breadth 0.5 m, upper body 0.9 m
//      up from the centroid, head width 0.25 m, 0.45 m up from the centroid, 0.35 m down from the
//      top-most point: a 0.25 × 0.35 m section;
//   F. its VFH (Rusu et al. 2010) with the size component, from the real viewpoint (the camera).
// The frames: C the camera's optical frame (x right, y down, z forward); L the level frame of
// the same camera (LevelFromCamera: x the camera's x made horizontal, y forward along the floor,
// z up, origin the camera's); A a section's aligned frame (its z the axis the PCA made vertical).
// Everything here is a pure function of its inputs.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/config.h"
#include "perception/ground_plane/ground_plane.h"

namespace crowdbench::perception::head_detector {

/// Bins of PCL's VFHSignature308: f1, f2, f3 (45 each), the size component (45: distance to
/// the centroid in cm, 0–44), the viewpoint component (128). Each part sums to about 100 (%).
inline constexpr int kVfhBins = 308;
using Descriptor = std::array<float, kVfhBins>;
/// Where each of the five parts starts in a Descriptor, and its length.
inline constexpr std::array<std::pair<int, int>, 5> kVfhParts{
    {{0, 45}, {45, 45}, {90, 45}, {135, 45}, {180, 128}}};

struct ExtractionConfig {
  double max_range_m = 8.0;   ///< Not the paper's: keeps the voxel count far from int32 overflow.
  double voxel_m = 0.03;      ///< Sec. III-A.
  ground_plane::GroundPlaneConfig ground;  ///< Sec. III-B: 0.1 m band.
  double cluster_tolerance_m = 0.06;       ///< Sec. III-C.
  double slice_width_m = 0.6;              ///< Sec. III-D.
  double slice_overlap_m = 0.2;            ///< Sec. III-D: 1/3 of the slice width.
  double shoulder_width_m = 0.5;           ///< Sec. III-E, from [14].
  double upper_body_height_m = 0.9;        ///< Sec. III-E: stature − crotch height.
  double head_width_m = 0.25;              ///< Sec. III-E.
  double head_crop_height_m = 0.45;        ///< Sec. III-E: "from centroid to 0.45 m".
  double head_height_m = 0.35;             ///< Sec. III-E: "referenced from the top most point".
  /// Not the paper's: a section with fewer points after any step is no candidate (a PCA and a
  /// VFH of a handful of voxels mean nothing; a head at 4 m keeps ~60 voxels of 3 cm).
  int min_section_points = 15;
  /// Not the paper's (it gives none): neighbourhood of the normals VFH is computed from. Three
  /// voxels: on the tests' synthetic Kinect v1 clouds two voxels (0.06 m) gave noisier normals
  /// and fewer held-out heads classified right (29 against 34 of 45 at 2.6–5 m, trained on 300
  /// scenes of one object each).
  double normal_radius_m = 0.09;
  /// Threads of the voxel grid's two halves, the sections and VFH (results do not depend on it).
  int threads = 2;
  void Serialize(config::Archive& a);
};

/// Sec. III-A: the valid points of `cloud_C` (finite, within max_range_m) through PCL's voxel
/// grid of voxel_m, run on its two halves x < 0 and x ≥ 0 (x = 0 is a voxel boundary) on up to
/// `threads` threads: PCL's voxels of one pass, the left half's first. @param valid_points the
/// count before the grid.
pcl::PointCloud<pcl::PointXYZ> ValidVoxels(const pcl::PointCloud<pcl::PointXYZ>& cloud_C,
                                           const ExtractionConfig& config,
                                           int* valid_points = nullptr);

/// R_LC: rows are L's axes in C (p_L = R_LC p_C). @param up_C the vertical in C (UpInCamera).
Eigen::Matrix3d LevelFromCamera(const Eigen::Vector3d& up_C);

/// Points of one (sub)cluster in its aligned frame A, each with its index into the cloud it
/// came from; X_AL takes level-frame points into A (identity before the first alignment).
struct Section {
  std::vector<Eigen::Vector3d> p_A;
  std::vector<int> index;
  Eigen::Isometry3d X_AL = Eigen::Isometry3d::Identity();
  Eigen::Vector3d Centroid() const;  ///< Eq. 1.
};

/// Sec. III-E, Eq. 1–5: rotates the section about its centroid so that v3, the eigenvector of
/// the largest eigenvalue of the covariance C (Eq. 2), signed to point up (+z: "from lower part
/// of human body towards the head"), lies along +z: axis r = v3 × e_z, angle θ = acos(v3 · e_z).
/// @return θ in degrees (0 for fewer than 3 points).
double AlignPrincipalAxis(Section* section);

/// The section's up axis (+z of A) in L: the principal axis of its last alignment.
Eigen::Vector3d AxisL(const Section& section);

/// The crops of Sec. III-E, in A. Bounds are inclusive; "referenced from the centroid" means
/// from the centroid of the section as it is when the crop is made.
/// |x − x̄| ≤ width/2: the width across the view (shoulders, head).
void CropWidth(Section* section, double width_m);
/// z̄ ≤ z ≤ z̄ + height: the part above the centroid (upper body; 0.45 m head crop).
void CropHeightFromCentroid(Section* section, double height_m);
/// z ≥ z_max − height: the top of the section (0.35 m head).
void CropHeightFromTop(Section* section, double height_m);

/// Point counts along Sec. III-E for one slice.
struct SectionSizes {
  int slice = 0;       ///< Points of the slice.
  int upper_body = 0;  ///< After the 0.5 m and 0.9 m crops.
  int head = 0;        ///< After the last crop.
};

/// The whole of Sec. III-E on one slice: align, then each of the five crops followed by an
/// alignment (six alignments). @return nullopt when a step leaves fewer than
/// min_section_points points (`sizes` is then left as it was).
std::optional<Section> ExtractHeadSection(Section slice, const ExtractionConfig& config,
                                          SectionSizes* sizes = nullptr);

/// Sec. III-D: a cluster's slices (indices into p_L), along L's x from the cluster's left-most
/// point: [x0 + k·(width − overlap), x0 + k·(width − overlap) + width], k = 0, 1, … until a slice
/// reaches the right-most point. A cluster narrower than a slice is one slice.
std::vector<std::vector<int>> SliceCluster(const std::vector<Eigen::Vector3d>& p_L,
                                           const std::vector<int>& cluster, double width_m,
                                           double overlap_m);

/// Sec. III-F: the VFH of `points_C` (camera frame) seen from `viewpoint_C` (the camera: its
/// origin): normals from the neighbours within normal_radius_m, oriented towards the viewpoint;
/// a point with too few neighbours for a normal is left out (PCL bins a NaN normal into the
/// last viewpoint bin); size component filled (setFillSizeComponent). nullopt below 3 points.
std::optional<Descriptor> ComputeVfh(const pcl::PointCloud<pcl::PointXYZ>& points_C,
                                     double normal_radius_m,
                                     const Eigen::Vector3f& viewpoint_C = Eigen::Vector3f::Zero());

/// One head section and its descriptor.
struct HeadCandidate {
  /// Centroid of the head section, camera frame (m). It lies on the visible surface and takes in
  /// the neck: at 3 m it is 0.07–0.14 m from the head's centre (the tests' synthetic people),
  /// inside the paper's 0.15 m (Sec. IV).
  Eigen::Vector3d head_C{0, 0, 0};
  Eigen::Vector3d axis_C{0, 0, 1};  ///< Its principal axis after the last alignment, in C.
  double tilt_deg = 0;              ///< Angle between axis_C and the vertical.
  /// The section's bounding box projected on the floor: x, y of L (m), for the merge (III-F).
  Eigen::AlignedBox2d floor_box_L;
  /// The section's bounding box in its own frame A after the last alignment (x across the
  /// view, z along its principal axis: the box the last crops cut, Sec. III-E), the paper's
  /// "detected bounding box" (Sec. IV); X_CA places A in the camera frame.
  Eigen::AlignedBox3d box_A;
  Eigen::Isometry3d X_CA = Eigen::Isometry3d::Identity();
  Descriptor vfh{};
  int cluster = 0;  ///< Index of its Euclidean cluster in this frame.
  int slice = 0;    ///< Index of its slice in that cluster, left to right.
  int cluster_points = 0;
  SectionSizes sizes;
};

/// Candidates of one cloud, with what the stages did.
struct Extraction {
  std::vector<HeadCandidate> candidates;
  std::optional<Eigen::Vector4d> ground_C;  ///< The plane removed: fitted, else the fallback.
  bool ground_fitted = false;               ///< RANSAC found one in this cloud.
  /// "voxel", "ground", "clusters", "slices", "pca", "vfh" (ms).
  std::map<std::string, double> stage_ms;
  /// "points_valid", "points_voxel", "points_above_floor", "clusters", "slices", "sections",
  /// "candidates".
  std::map<std::string, int> counts;
};

/// Sec. III-A–F on a cloud in the camera frame (NaN points allowed). @param up_C the vertical in
/// C (ground_plane::UpInCamera). @param fallback_ground_C used when RANSAC finds no plane
/// (a previous frame's); with neither, nothing is removed: "our detection method does not rely on
/// removal of ground plane" (III-B).
Extraction ExtractHeadCandidates(const pcl::PointCloud<pcl::PointXYZ>& cloud_C,
                                 const Eigen::Vector3d& up_C, const ExtractionConfig& config,
                                 const std::optional<Eigen::Vector4d>& fallback_ground_C = {});

/// A training sample: a candidate's descriptor and its label.
struct LabelledDescriptor {
  Descriptor vfh{};
  int label = -1;                   ///< +1 a head, −1 anything else.
  Eigen::Vector3d head_C{0, 0, 0};  ///< The candidate's centre (camera frame).
};

/// Training samples of one cloud: every candidate, positive when its centre lies within
/// match_m of a true head centre (camera frame), negative otherwise. 0.15 m is the paper's
/// true-positive distance (Sec. IV: "nearly half width of a human head").
std::vector<LabelledDescriptor> CutTrainingSamples(const pcl::PointCloud<pcl::PointXYZ>& cloud_C,
                                                   const Eigen::Vector3d& up_C,
                                                   const std::vector<Eigen::Vector3d>& true_heads_C,
                                                   const ExtractionConfig& config,
                                                   double match_m = 0.15);

}  // namespace crowdbench::perception::head_detector

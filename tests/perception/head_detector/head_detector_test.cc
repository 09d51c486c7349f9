#include "perception/head_detector/head_detector.h"

#include <gtest/gtest.h>
#include <pcl/filters/voxel_grid.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <regex>
#include <set>

#include "common/error.h"
#include "common/rng.h"
#include "tests/perception/head_detector/synthetic_scene.h"

namespace crowdbench::perception::head_detector {
namespace {

namespace fs = std::filesystem;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using synthetic::Body;
using synthetic::BodyPose;
using synthetic::MakeBody;
using synthetic::Scene;

constexpr double kDeg = 180.0 / M_PI;

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * kDeg;
}

Cloud Voxelise(const Cloud& cloud, double leaf_m) {
  auto valid = std::make_shared<Cloud>();
  for (const auto& p : cloud.points)
    if (std::isfinite(p.z)) valid->push_back(p);
  pcl::VoxelGrid<pcl::PointXYZ> voxel;
  voxel.setLeafSize(leaf_m, leaf_m, leaf_m);
  voxel.setInputCloud(valid);
  Cloud out;
  voxel.filter(out);
  return out;
}

// The camera of the scene tests: 1.2 m high, looking along world +x, pitched 5° down.
Eigen::Isometry3d SceneCamera() { return synthetic::CameraPose({0, 0, 1.2}, 0, 5); }

Scene WithFloor() {
  Scene s;
  s.planes.push_back({Eigen::Vector3d::UnitZ(), 0.0});
  return s;
}

// Every point of `cloud` (camera frame) as a Section in the camera's level frame.
Section LevelSection(const Cloud& cloud, const Eigen::Isometry3d& X_WC) {
  const Eigen::Matrix3d R_LC = LevelFromCamera(ground_plane::UpInCamera(X_WC));
  Section s;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud.points[i];
    s.p_A.push_back(R_LC * Eigen::Vector3d(p.x, p.y, p.z));
    s.index.push_back(static_cast<int>(i));
  }
  return s;
}

Eigen::Vector3d WorldToLevel(const Eigen::Vector3d& v_W, const Eigen::Isometry3d& X_WC) {
  return LevelFromCamera(ground_plane::UpInCamera(X_WC)) * X_WC.linear().transpose() * v_W;
}

double PartSum(const Descriptor& d, int part) {
  const auto [begin, length] = kVfhParts[part];
  return std::accumulate(d.begin() + begin, d.begin() + begin + length, 0.0);
}

double Distance(const Descriptor& a, const Descriptor& b) {
  double s = 0;
  for (int i = 0; i < kVfhBins; ++i) s += (a[i] - b[i]) * (a[i] - b[i]) * 1e-4;  // percentages / 100
  return std::sqrt(s);
}

// ---------------------------------------------------------------------------------------------
// Frames

TEST(LevelFrameTest, LevelCameraGivesRightForwardUp) {
  // A level camera: world up is −y in C, so L = (x_C, z_C, −y_C).
  const Eigen::Matrix3d R_LC = LevelFromCamera({0, -1, 0});
  EXPECT_TRUE(R_LC.row(0).isApprox(Eigen::RowVector3d(1, 0, 0), 1e-12));
  EXPECT_TRUE(R_LC.row(1).isApprox(Eigen::RowVector3d(0, 0, 1), 1e-12));
  EXPECT_TRUE(R_LC.row(2).isApprox(Eigen::RowVector3d(0, -1, 0), 1e-12));
  // Pitched: L's z is still world up, its x still the camera's right.
  const Eigen::Isometry3d X_WC = synthetic::CameraPose({0, 0, 1}, 30, 20);
  const Eigen::Matrix3d R = LevelFromCamera(ground_plane::UpInCamera(X_WC));
  EXPECT_LT(AngleDeg(R.transpose() * Eigen::Vector3d::UnitZ(), X_WC.linear().transpose().col(2)), 1e-9);
  EXPECT_LT(AngleDeg(R.row(0).transpose(), Eigen::Vector3d::UnitX()), 1e-9);  // no roll: x_C level
}

// ---------------------------------------------------------------------------------------------
// Sec. III-D: slicing

TEST(SliceClusterTest, SlidingWindowOfSixtyCentimetresOverlappingByTwenty) {
  // 28 points at x = 0.055 i (0 … 1.485 m). Slices start every 0.6 − 0.2 = 0.4 m from the
  // left-most point: [0, 0.6], [0.4, 1.0], [0.8, 1.4], [1.2, 1.8]; the fourth reaches the
  // right-most point, so there are four. No point lies within 5 mm of a bound.
  std::vector<Eigen::Vector3d> p_L;
  std::vector<int> cluster;
  for (int i = 0; i < 28; ++i) {
    p_L.emplace_back(0.055 * i, 3.0, 1.0 + 0.01 * i);
    cluster.push_back(i);
  }
  auto range = [](int a, int b) {
    std::vector<int> v(b - a + 1);
    std::iota(v.begin(), v.end(), a);
    return v;
  };
  const auto slices = SliceCluster(p_L, cluster, 0.6, 0.2);
  ASSERT_EQ(slices.size(), 4u);
  EXPECT_EQ(slices[0], range(0, 10));   // 0.55 ≤ 0.6 < 0.605
  EXPECT_EQ(slices[1], range(8, 18));   // 0.385 < 0.4 ≤ 0.44 … 0.99 ≤ 1.0
  EXPECT_EQ(slices[2], range(15, 25));  // 0.825 … 1.375
  EXPECT_EQ(slices[3], range(22, 27));  // 1.21 … 1.485
  // A cluster narrower than a slice is one slice.
  EXPECT_EQ(SliceCluster(p_L, range(0, 7), 0.6, 0.2).size(), 1u);
}

TEST(SliceClusterTest, EveryIntervalAsWideAsTheOverlapLiesInOneSlice) {
  // The paper's guarantee: with slices overlapping by 0.2 m, any part of the cluster at most
  // 0.2 m wide lies whole in at least one slice.
  Rng rng(5);
  std::vector<Eigen::Vector3d> p_L;
  std::vector<int> cluster;
  for (int i = 0; i < 400; ++i) {
    p_L.emplace_back(rng.Uniform(-1.3, 1.7), 2.0, rng.Uniform(0, 2));
    cluster.push_back(i);
  }
  const auto slices = SliceCluster(p_L, cluster, 0.6, 0.2);
  for (int trial = 0; trial < 200; ++trial) {
    const double a = rng.Uniform(-1.3, 1.5);
    std::set<int> part;
    for (int i : cluster)
      if (p_L[i].x() >= a && p_L[i].x() <= a + 0.2) part.insert(i);
    const bool whole = std::any_of(slices.begin(), slices.end(), [&](const std::vector<int>& s) {
      const std::set<int> in(s.begin(), s.end());
      return std::includes(in.begin(), in.end(), part.begin(), part.end());
    });
    EXPECT_TRUE(whole) << "part [" << a << ", " << a + 0.2 << "]";
  }
}

// ---------------------------------------------------------------------------------------------
// Sec. III-E: PCA alignment and crops

// A cylinder of radius 0.15 m and 1.3 m with a sphere of 0.11 m above it, its axis `axis_W`,
// standing 3 m in front of the scene camera; its visible surface, voxelised to 3 cm.
Section CylinderAndSphere(const Eigen::Vector3d& axis_W) {
  Scene scene;
  synthetic::Object o;
  const Eigen::Vector3d base(3.0, 0, 0.3);
  o.capsules.push_back({base, base + axis_W * 1.3, 0.15});
  o.spheres.push_back({base + axis_W * 1.5, 0.11});
  scene.objects.push_back(o);
  const Eigen::Isometry3d X_WC = SceneCamera();
  return LevelSection(Voxelise(synthetic::Render(scene, synthetic::Kinect(), X_WC, 1.0, 7), 0.03), X_WC);
}

TEST(PcaAlignmentTest, RecoversTheAxisOfATiltedBody) {
  // The largest variance of an elongated body lies along its axis: one alignment (Eq. 1–5)
  // finds it within 2° whatever the tilt, and then leaves it vertical.
  const Eigen::Isometry3d X_WC = SceneCamera();
  for (double tilt_deg : {25.0, 40.0}) {
    for (double dir_deg : {90.0, 0.0, 135.0}) {  // sideways, towards the camera's axis, between
      const double t = tilt_deg / kDeg, d = dir_deg / kDeg;
      const Eigen::Vector3d axis_W(std::sin(t) * std::cos(d), std::sin(t) * std::sin(d), std::cos(t));
      Section s = CylinderAndSphere(axis_W);
      ASSERT_GT(s.p_A.size(), 200u);
      const double theta = AlignPrincipalAxis(&s);
      EXPECT_NEAR(theta, tilt_deg, 2.0) << "dir " << dir_deg;
      EXPECT_LT(AngleDeg(AxisL(s), WorldToLevel(axis_W, X_WC)), 2.0)
          << "tilt " << tilt_deg << " dir " << dir_deg;
      EXPECT_LT(AlignPrincipalAxis(&s), 0.01) << "a second alignment has nothing left to turn";
    }
  }
}

TEST(PcaAlignmentTest, HeadSectionFollowsTheLeaningUpperBody) {
  // Legs vertical, upper body leaning 25° or 40° in four directions. The first alignment sees
  // the whole body, whose axis lies between the legs' and the torso's (about half the lean off);
  // each crop leaves less of the legs and the repeated alignments (III-E: "after each cropping
  // operation we apply PCA and align") end on the head and neck. Expected: the head section
  // holds the head — its centre within 0.15 m of the head centre, the paper's true-positive
  // distance (Sec. IV) — its axis within 10° of the upper body's, at most half the first
  // alignment's error at 40°, and the section is left aligned (a further alignment turns nothing). (Not within 2°: a single view samples only the visible surface,
  // whose principal axis leans towards the camera and, seen at an angle, to the side.)
  const Eigen::Isometry3d X_WC = SceneCamera();
  ExtractionConfig config;
  for (double lean_deg : {25.0, 40.0}) {
    for (double dir_deg : {90.0, -90.0, 0.0, 180.0}) {  // to its left, right, front, back
      BodyPose pose;
      pose.floor_W = {3.0, 0.0};
      pose.yaw_deg = 180;  // facing the camera
      pose.lean_deg = lean_deg;
      pose.lean_dir_deg = dir_deg;
      const Body body = MakeBody(pose);
      Scene scene;
      scene.objects.push_back(body.object);
      const Cloud cloud = Voxelise(synthetic::Render(scene, synthetic::Kinect(), X_WC, 1.0, 3), 0.03);
      const Eigen::Vector3d upper_L = WorldToLevel(body.axis_W, X_WC);
      Section whole = LevelSection(cloud, X_WC);
      AlignPrincipalAxis(&whole);
      const double first_deg = AngleDeg(AxisL(whole), upper_L);
      if (lean_deg == 40 && std::abs(dir_deg) == 90) {
        EXPECT_GT(first_deg, 15.0);
      }
      const auto head = ExtractHeadSection(LevelSection(cloud, X_WC), config);
      ASSERT_TRUE(head.has_value());
      EXPECT_LT(AngleDeg(AxisL(*head), upper_L), 10.0)
          << "lean " << lean_deg << " dir " << dir_deg << ", first alignment " << first_deg << "°";
      Eigen::Vector3d centre_C(0, 0, 0);
      for (int i : head->index) centre_C += Eigen::Vector3d(cloud[i].x, cloud[i].y, cloud[i].z);
      centre_C /= head->index.size();
      EXPECT_LT((X_WC * centre_C - body.head_W).norm(), 0.15) << "lean " << lean_deg << " dir " << dir_deg;
      Section again = *head;  // the last crop was followed by an alignment too
      EXPECT_LT(AlignPrincipalAxis(&again), 0.01);
    }
  }
}

// The crop test's grid: x at odd multiples of 0.03 m up to ±0.45 (16 columns, mean 0), z from
// 0.015 to 2.565 m in 0.03 m steps (86 rows, mean 1.29), y = 0.
Section Grid() {
  Section s;
  for (int i = 0; i < 16; ++i) {
    const double x = (i % 2 ? -1 : 1) * 0.03 * (2 * (i / 2) + 1);
    for (int j = 0; j < 86; ++j) {
      s.p_A.emplace_back(x, 0.0, 0.015 + 0.03 * j);
      s.index.push_back(static_cast<int>(s.index.size()));
    }
  }
  return s;
}

// Indices of Grid() points with |x| ≤ max_x and z in [z_lo, z_hi].
std::set<int> GridIndices(double max_x, double z_lo, double z_hi) {
  std::set<int> out;
  const Section g = Grid();
  for (size_t i = 0; i < g.p_A.size(); ++i)
    if (std::abs(g.p_A[i].x()) <= max_x && g.p_A[i].z() >= z_lo && g.p_A[i].z() <= z_hi)
      out.insert(g.index[i]);
  return out;
}

std::set<int> Indices(const Section& s) { return {s.index.begin(), s.index.end()}; }

TEST(CropTest, ExactlyThePointsInsideEachCropSurvive) {
  // By hand, every bound 1 cm from the nearest point:
  //   shoulders 0.5 m about x̄ = 0: |x| ≤ 0.25 → 8 columns (±0.03 … ±0.21);
  //   upper body 0.9 m above z̄ = 1.29: z in [1.29, 2.19] → 30 rows (1.305 … 2.175);
  //   head width 0.25 m: |x| ≤ 0.125 → 4 columns (±0.03, ±0.09);
  //   0.45 m above z̄ = (1.305 + 2.175) / 2 = 1.74: z in [1.74, 2.19] → 15 rows (1.755 …);
  //   0.35 m below the top 2.175: z ≥ 1.825 → 12 rows (1.845 … 2.175).
  Section s = Grid();
  CropWidth(&s, 0.5);
  EXPECT_EQ(Indices(s), GridIndices(0.22, 0, 3));
  EXPECT_EQ(s.p_A.size(), 8u * 86);
  CropHeightFromCentroid(&s, 0.9);
  EXPECT_EQ(Indices(s), GridIndices(0.22, 1.30, 2.18));
  EXPECT_EQ(s.p_A.size(), 8u * 30);
  CropWidth(&s, 0.25);
  EXPECT_EQ(Indices(s), GridIndices(0.10, 1.30, 2.18));
  EXPECT_EQ(s.p_A.size(), 4u * 30);
  CropHeightFromCentroid(&s, 0.45);
  EXPECT_EQ(Indices(s), GridIndices(0.10, 1.75, 2.18));
  EXPECT_EQ(s.p_A.size(), 4u * 15);
  CropHeightFromTop(&s, 0.35);
  EXPECT_EQ(Indices(s), GridIndices(0.10, 1.84, 2.18));
  EXPECT_EQ(s.p_A.size(), 4u * 12);
}

TEST(CropTest, HeadSectionOfTheGridUprightOrTilted) {
  // The grid's largest variance is vertical at every step, so the alignments turn nothing and
  // ExtractHeadSection keeps the same 48 points as the bare crops. Tilted by 30° (about the
  // forward axis, or the view axis), the first alignment stands it up again about its centroid:
  // the same 48 points.
  const std::set<int> expected = GridIndices(0.10, 1.84, 2.18);
  ExtractionConfig config;
  SectionSizes sizes;
  const auto upright = ExtractHeadSection(Grid(), config, &sizes);
  ASSERT_TRUE(upright.has_value());
  EXPECT_EQ(Indices(*upright), expected);
  EXPECT_EQ(sizes.slice, 16 * 86);
  EXPECT_EQ(sizes.upper_body, 8 * 30);
  EXPECT_EQ(sizes.head, 48);
  for (const Eigen::Vector3d axis : {Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX()}) {
    Section tilted = Grid();
    const Eigen::AngleAxisd turn(30 / kDeg, axis);
    for (auto& p : tilted.p_A) p = turn * p + Eigen::Vector3d(1, 4, 0.5);
    const auto head = ExtractHeadSection(tilted, config);
    ASSERT_TRUE(head.has_value());
    EXPECT_EQ(Indices(*head), expected) << "tilted about " << axis.transpose();
    EXPECT_LT(AngleDeg(AxisL(*head), turn * Eigen::Vector3d::UnitZ()), 0.01);
  }
}

// ---------------------------------------------------------------------------------------------
// Sec. III-F: VFH

TEST(VfhTest, SizeComponentOfASphereIsItsRadius) {
  // Every point of a sphere shell of radius 0.10 m lies 10 cm from its centroid: the size
  // component (distance to the centroid in cm, one bin per cm) is all in bin 10. Each part is a
  // histogram of percentages: f1–f4 sum to 100 n/(n − 1), the viewpoint part to 100.
  Cloud sphere;
  const int n = 600;
  for (int i = 0; i < n; ++i) {  // Fibonacci sphere
    const double z = 1 - (2.0 * i + 1) / n, r = std::sqrt(1 - z * z), phi = i * M_PI * (3 - std::sqrt(5.0));
    sphere.push_back(pcl::PointXYZ(0.1f * float(r * std::cos(phi)), 0.1f * float(r * std::sin(phi)),
                                   2.5f + 0.1f * float(z)));
  }
  const auto vfh = ComputeVfh(sphere, 0.06);
  ASSERT_TRUE(vfh.has_value());
  const auto [size_begin, size_length] = kVfhParts[3];
  EXPECT_NEAR((*vfh)[size_begin + 10], 100.0 * n / (n - 1), 0.5);
  EXPECT_NEAR(PartSum(*vfh, 3), 100.0 * n / (n - 1), 0.5);
  for (int part = 0; part < 3; ++part) EXPECT_NEAR(PartSum(*vfh, part), 100.0 * n / (n - 1), 0.5);
  EXPECT_NEAR(PartSum(*vfh, 4), 100.0, 0.5);
  (void)size_length;
}

TEST(VfhTest, APointWithoutANormalIsLeftOut) {
  // A point with no neighbour within the normal radius has no normal: the descriptor is the one
  // of the cloud without it (PCL would bin its NaN normal and count it in the centroid).
  Cloud patch;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j)
      patch.push_back(pcl::PointXYZ(0.02f * i, 0.02f * j, 2.0f + 0.01f * float(std::sin(i + 0.5 * j))));
  Cloud with_stray = patch;
  with_stray.push_back(pcl::PointXYZ(1.0f, 1.0f, 3.0f));
  const auto a = ComputeVfh(patch, 0.09), b = ComputeVfh(with_stray, 0.09);
  ASSERT_TRUE(a.has_value() && b.has_value());
  EXPECT_EQ(*a, *b);
}

// The head candidate of a person seen by the scene camera: the candidate nearest their head.
std::optional<HeadCandidate> HeadOf(const BodyPose& pose, double noise, uint64_t seed,
                                    Eigen::Vector3d* head_C = nullptr) {
  Scene scene = WithFloor();
  const Body body = MakeBody(pose);
  scene.objects.push_back(body.object);
  const Eigen::Isometry3d X_WC = SceneCamera();
  const Extraction ex = ExtractHeadCandidates(synthetic::Render(scene, synthetic::Kinect(), X_WC, noise, seed),
                                              ground_plane::UpInCamera(X_WC), ExtractionConfig{});
  const Eigen::Vector3d truth_C = X_WC.inverse() * body.head_W;
  if (head_C) *head_C = truth_C;
  std::optional<HeadCandidate> best;
  for (const HeadCandidate& c : ex.candidates)
    if (!best || (c.head_C - truth_C).norm() < (best->head_C - truth_C).norm()) best = c;
  return best;
}

// A box of `size` (width across the view, depth, height) centred at `centre_W`, alone, as the
// scene camera sees it through the voxel grid.
Cloud BoxCloud(const Eigen::Vector3d& centre_W, const Eigen::Vector3d& size, double yaw_deg,
               double noise, uint64_t seed) {
  Scene scene;
  synthetic::Object o;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = Eigen::AngleAxisd(yaw_deg / kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_WB.translation() = centre_W;
  o.boxes.push_back({X_WB, Eigen::Vector3d(size.y(), size.x(), size.z()) / 2});
  scene.objects.push_back(o);
  return Voxelise(synthetic::Render(scene, synthetic::Kinect(), SceneCamera(), noise, seed), 0.03);
}

TEST(VfhTest, HeadAndShouldersFillEveryPartAndDifferFromABox) {
  BodyPose pose;
  pose.floor_W = {3.0, 0.2};
  pose.yaw_deg = 180;
  std::vector<Descriptor> heads, boxes;
  for (uint64_t seed = 1; seed <= 4; ++seed) {  // four draws of the sensor's noise
    Eigen::Vector3d truth_C;
    const auto head = HeadOf(pose, 1.0, seed, &truth_C);
    ASSERT_TRUE(head.has_value());
    EXPECT_LT((head->head_C - truth_C).norm(), 0.15);
    heads.push_back(head->vfh);
    // All five parts hold mass, the size component included (it stays zero unless filled),
    // each about 100 (%).
    for (int part = 0; part < 5; ++part) {
      EXPECT_GT(PartSum(head->vfh, part), 90.0) << "part " << part;
      EXPECT_LT(PartSum(head->vfh, part), 110.0) << "part " << part;
    }
    // A box of the head section's size (0.25 × 0.25 × 0.35 m) where the head is.
    const auto box = ComputeVfh(BoxCloud(SceneCamera() * truth_C, {0.25, 0.25, 0.35}, 10, 1.0, 10 + seed), 0.09);
    ASSERT_TRUE(box.has_value());
    boxes.push_back(*box);
  }
  // The same person under other noise is much nearer — at most half as far on average — than
  // the box.
  double same = 0, other = 0;
  int n_same = 0, n_other = 0;
  for (size_t i = 0; i < heads.size(); ++i) {
    for (size_t j = 0; j < heads.size(); ++j) {
      if (i < j) same += Distance(heads[i], heads[j]), n_same++;
      other += Distance(heads[i], boxes[j]), n_other++;
    }
  }
  same /= n_same;
  other /= n_other;
  EXPECT_LT(same, 0.5 * other) << "person–person " << same << ", person–box " << other;
  std::printf("VFH distance: person–person %.3f, person–box %.3f\n", same, other);
}

// ---------------------------------------------------------------------------------------------
// Sec. III-F: the SVM

// Samples of one object alone on the floor 2.5–4 m away (where the sensor's depth step is at
// most 5 cm): heads (the candidates within 0.15 m of the head) and non-heads (the rest of the
// body's candidates, or every candidate of a box, a pillar or a pole).
std::vector<LabelledDescriptor> ObjectSamples(uint64_t seed, const ExtractionConfig& config = {}) {
  Rng rng(seed);
  Scene scene = WithFloor();
  std::vector<Eigen::Vector3d> heads_C;
  const Eigen::Isometry3d X_WC = SceneCamera();
  const Eigen::Vector2d at(rng.Uniform(2.5, 4.0), rng.Uniform(-0.6, 0.6));
  const int kind = static_cast<int>(seed % 4);
  if (kind <= 1) {  // half the scenes: a person
    BodyPose pose;
    pose.floor_W = at;
    pose.yaw_deg = rng.Uniform(0, 360);
    pose.lean_deg = rng.Uniform(0, 35);
    pose.lean_dir_deg = rng.Uniform(0, 360);
    pose.scale = rng.Uniform(0.9, 1.1);
    const Body body = MakeBody(pose);
    scene.objects.push_back(body.object);
    heads_C.push_back(X_WC.inverse() * body.head_W);
  } else if (kind == 2) {  // a box: a cabinet, a bin, a parcel on a table
    synthetic::Object o;
    const Eigen::Vector3d size(rng.Uniform(0.2, 1.0), rng.Uniform(0.2, 0.8), rng.Uniform(0.3, 1.9));
    Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
    X_WB.linear() = Eigen::AngleAxisd(rng.Uniform(0, M_PI), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X_WB.translation() = Eigen::Vector3d(at.x(), at.y(), size.z() / 2);
    o.boxes.push_back({X_WB, size / 2});
    scene.objects.push_back(o);
  } else {  // a pillar or a pole, flat on top
    synthetic::Object o;
    const double r = rng.Uniform(0.04, 0.3);
    o.cylinders.push_back({Eigen::Vector3d(at.x(), at.y(), 0.0),
                           Eigen::Vector3d(at.x(), at.y(), rng.Uniform(1.0, 2.5)), r});
    scene.objects.push_back(o);
  }
  const Cloud cloud = synthetic::Render(scene, synthetic::Kinect(), X_WC, rng.Uniform(0.5, 2), seed);
  return CutTrainingSamples(cloud, ground_plane::UpInCamera(X_WC), heads_C, config);
}

std::vector<LabelledDescriptor> ObjectSamples(uint64_t first, uint64_t count,
                                              const ExtractionConfig& config = {}) {
  std::vector<LabelledDescriptor> out;
  for (uint64_t s = first; s < first + count; ++s) {
    const auto some = ObjectSamples(s, config);
    out.insert(out.end(), some.begin(), some.end());
  }
  return out;
}

int Count(const std::vector<LabelledDescriptor>& v, int label) {
  return static_cast<int>(std::count_if(v.begin(), v.end(), [&](const auto& s) { return s.label == label; }));
}

// One SVM for the suite (cross-validated training takes a few seconds).
const HeadSvm& TrainedSvm() {
  static const HeadSvm svm = [] {
    const auto train = ObjectSamples(1, 60);
    SvmTraining t;
    t.k_fold = 5;
    return HeadSvm::Train(train, t);
  }();
  return svm;
}

TEST(HeadSvmTest, CutSamplesLabelTheCandidatesNearTheHead) {
  // A person alone: each positive lies within 0.15 m of the head, each negative farther away;
  // the head gives at least one positive (its slice); the rest of the body gives negatives.
  BodyPose pose;
  pose.floor_W = {3.5, -0.3};
  pose.yaw_deg = 200;
  const Body body = MakeBody(pose);
  Scene scene = WithFloor();
  scene.objects.push_back(body.object);
  const Eigen::Isometry3d X_WC = SceneCamera();
  const Eigen::Vector3d head_C = X_WC.inverse() * body.head_W;
  const auto samples = CutTrainingSamples(synthetic::Render(scene, synthetic::Kinect(), X_WC, 1.0, 4),
                                          ground_plane::UpInCamera(X_WC), {head_C}, ExtractionConfig{});
  ASSERT_GE(Count(samples, +1), 1);
  for (const auto& s : samples) {
    if (s.label > 0) {
      EXPECT_LE((s.head_C - head_C).norm(), 0.15);
    } else {
      EXPECT_GT((s.head_C - head_C).norm(), 0.15);
    }
  }
}

TEST(HeadSvmTest, TrainedOnSyntheticScenesClassifiesHeldOutOnes) {
  // Trained on 60 scenes of one object each (people in any pose, boxes, pillars, poles), the SVM
  // tells at least 90 % of the heads and 90 % of the other candidates of 40 further scenes.
  const HeadSvm& svm = TrainedSvm();
  const auto test = ObjectSamples(1001, 40);
  int heads = 0, heads_right = 0, others = 0, others_right = 0;
  for (const auto& s : test) {
    const bool head = svm.Margin(s.vfh) > 0;
    if (s.label > 0) heads++, heads_right += head;
    else others++, others_right += !head;
  }
  ASSERT_GE(heads, 10);
  ASSERT_GE(others, 10);
  EXPECT_GE(heads_right, 0.9 * heads) << heads_right << " of " << heads << " heads";
  EXPECT_GE(others_right, 0.9 * others) << others_right << " of " << others << " others";
  std::printf("SVM: C %g, gamma %g, %d support vectors; held out: %d/%d heads, %d/%d others\n",
              svm.C(), svm.gamma(), svm.support_vectors(), heads_right, heads, others_right, others);
}

TEST(HeadSvmTest, ScoreIsAMonotoneMapOfTheMarginAndAgreesWithTheLabel) {
  EXPECT_DOUBLE_EQ(HeadSvm::ScoreOfMargin(0), 0.5);
  EXPECT_LT(HeadSvm::ScoreOfMargin(-1), HeadSvm::ScoreOfMargin(1));
  EXPECT_GT(HeadSvm::ScoreOfMargin(-30), 0);
  EXPECT_LT(HeadSvm::ScoreOfMargin(30), 1 + 1e-12);
  const HeadSvm& svm = TrainedSvm();
  // Positive margins on the heads it was trained on, most of them (the sign is the label's).
  const auto train = ObjectSamples(1, 20);
  int agree = 0;
  for (const auto& s : train) agree += (svm.Margin(s.vfh) > 0) == (s.label > 0);
  EXPECT_GE(agree, 0.9 * train.size());
}

TEST(HeadSvmTest, TrainingNeedsEnoughOfEachLabel) {
  std::vector<LabelledDescriptor> few(30);
  for (size_t i = 0; i < few.size(); ++i) few[i].label = i < 3 ? +1 : -1;
  EXPECT_THROW(HeadSvm::Train(few), Error);  // 3 heads for 10 folds
}

// ---------------------------------------------------------------------------------------------
// The model file

class ModelFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("head_detector_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return dir_ / name;
  }
  // The message of the Error that loading `path` throws ("" if none).
  static std::string LoadError(const fs::path& path) {
    try {
      HeadSvm::Load(path);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(ModelFileTest, RoundTripGivesTheSameDecisions) {
  const HeadSvm& svm = TrainedSvm();
  const fs::path path = dir_ / "heads.yml";
  svm.Save(path);
  // Identified on its first line; no temporary file left beside it.
  std::ifstream in(path);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, kModelHeader);
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().filename(), "heads.yml");
  const HeadSvm loaded = HeadSvm::Load(path);
  EXPECT_EQ(loaded.C(), svm.C());
  EXPECT_EQ(loaded.gamma(), svm.gamma());
  EXPECT_EQ(loaded.descriptor_scale(), svm.descriptor_scale());
  for (const auto& s : ObjectSamples(2001, 8)) EXPECT_EQ(loaded.Margin(s.vfh), svm.Margin(s.vfh));
}

TEST_F(ModelFileTest, AnotherDetectorsOrACorruptFileThrowsOneLineNamingIt) {
  const HeadSvm& svm = TrainedSvm();
  const fs::path good = dir_ / "heads.yml";
  svm.Save(good);
  std::ifstream in(good);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string body = text.substr(text.find('\n') + 1);
  // A plain OpenCV SVM file, another detector's header, a torch archive, a truncated model, a
  // model of another descriptor length, a missing file.
  std::vector<fs::path> bad = {
      Write("opencv_svm.yml", body),
      Write("aid_net.yml", "crowdbench aid_net model 1\n" + body),
      Write("aid_net.pt", std::string("PK\x03\x04\0\0archive/data.pkl", 22)),
      Write("truncated.yml", text.substr(0, text.size() * 2 / 3)),
      Write("length.yml", std::string(kModelHeader) + "\n" +
                              std::regex_replace(body, std::regex("descriptor_length: 308"),
                                                 "descriptor_length: 33")),
      dir_ / "missing.yml"};
  for (const fs::path& p : bad) {
    const std::string message = LoadError(p);
    EXPECT_NE(message.find(p.string()), std::string::npos) << p << ": " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << p << ": " << message;
  }
  EXPECT_NE(LoadError(bad[1]).find("not a head_vfh_svm model"), std::string::npos);
  // The method names its key too.
  HeadDetectorConfig config;
  config.model_path = bad[1].string();
  try {
    HeadDetector detector(config);
    ADD_FAILURE() << "no error for " << bad[1];
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key_path(), "perception.head_vfh_svm.model_path");
    EXPECT_NE(std::string(e.what()).find(bad[1].string()), std::string::npos);
  }
}

// ---------------------------------------------------------------------------------------------
// Sec. III-F: the merge

ScoredHead BoxHead(double x0, double y0, double x1, double y1, double score) {
  ScoredHead h;
  h.candidate.floor_box_L = Eigen::AlignedBox2d(Eigen::Vector2d(x0, y0), Eigen::Vector2d(x1, y1));
  h.score = score;
  return h;
}

TEST(MergeTest, OverlapAboveHalfMergesKeepingTheHigherScore) {
  // Unit squares shifted by s along x overlap by (1 − s) / (1 + s) (intersection over union):
  // s = 0.25 gives 0.6, s = 3/7 gives 0.4.
  EXPECT_NEAR(FloorOverlap(BoxHead(0, 0, 1, 1, 0).candidate.floor_box_L,
                           BoxHead(0.25, 0, 1.25, 1, 0).candidate.floor_box_L), 0.6, 1e-12);
  const auto merged = MergeHeads({BoxHead(0, 0, 1, 1, 0.7), BoxHead(0.25, 0, 1.25, 1, 0.9)});
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_EQ(merged[0].score, 0.9);
  const double s = 3.0 / 7.0;
  EXPECT_NEAR(FloorOverlap(BoxHead(0, 0, 1, 1, 0).candidate.floor_box_L,
                           BoxHead(s, 0, 1 + s, 1, 0).candidate.floor_box_L), 0.4, 1e-12);
  EXPECT_EQ(MergeHeads({BoxHead(0, 0, 1, 1, 0.7), BoxHead(s, 0, 1 + s, 1, 0.9)}).size(), 2u);
  // A chain: the best keeps its neighbour at 0.6 out, the one at 0.4 from the best stays.
  const auto chain = MergeHeads({BoxHead(0, 0, 1, 1, 0.5), BoxHead(0.25, 0, 1.25, 1, 0.8),
                                 BoxHead(2, 2, 3, 3, 0.6)});
  ASSERT_EQ(chain.size(), 2u);
  EXPECT_EQ(chain[0].score, 0.8);
  EXPECT_EQ(chain[1].score, 0.6);
  EXPECT_EQ(FloorOverlap(Eigen::AlignedBox2d(), BoxHead(0, 0, 1, 1, 0).candidate.floor_box_L), 0);
}

// ---------------------------------------------------------------------------------------------
// The method on whole frames

TEST(HeadDetectorConfigTest, KeysAndTheirChecks) {
  HeadDetectorConfig config;
  const std::vector<std::string> keys = config::CollectKeys([&](config::Archive& a) { config.Serialize(a); });
  for (const char* key : {"model_path", "voxel_m", "ground", "cluster_tolerance_m", "slice_width_m",
                          "slice_overlap_m", "shoulder_width_m", "upper_body_height_m", "head_width_m",
                          "head_crop_height_m", "head_height_m", "normal_radius_m", "min_score",
                          "merge_overlap", "threads"})
    EXPECT_EQ(std::count(keys.begin(), keys.end(), key), 1) << key;
  config.extraction.slice_overlap_m = 0.6;  // not less than the slice width
  EXPECT_THROW(config::ValidateOrThrow(config), ConfigError);
  config = {};
  config.extraction.voxel_m = 0.01;  // 20 m at 1 cm: PCL's voxel count would overflow
  config.extraction.max_range_m = 20;
  EXPECT_THROW(HeadDetector{config}, ConfigError);
}

struct TruthScene {
  Scene scene;
  std::vector<Eigen::Vector3d> heads_W;
  std::vector<bool> visible;  ///< At least half the head in view.
};

// The share of a head sphere's camera-facing surface that the camera sees (not hidden by
// anything, inside the image).
double VisibleShare(const Scene& scene, const Eigen::Vector3d& c_W, double r,
                    const Eigen::Isometry3d& X_WC) {
  const render::Intrinsics k = synthetic::Kinect();
  const Eigen::Vector3d o = X_WC.translation();
  int facing = 0, seen = 0;
  for (int i = 0; i < 200; ++i) {  // Fibonacci sphere
    const double z = 1 - (2.0 * i + 1) / 200, rr = std::sqrt(1 - z * z), phi = i * M_PI * (3 - std::sqrt(5.0));
    const Eigen::Vector3d n(rr * std::cos(phi), rr * std::sin(phi), z), q = c_W + 0.98 * r * n;
    if (n.dot(q - o) >= 0) continue;
    facing++;
    const Eigen::Vector3d q_C = X_WC.inverse() * q;
    const Eigen::Vector2d px = k.Project(q_C);
    if (q_C.z() <= 0 || px.x() < 0 || px.y() < 0 || px.x() > k.width - 1 || px.y() > k.height - 1) continue;
    seen += scene.Hit(o, (q - o).normalized()) >= (q - o).norm() - 0.03;
  }
  return facing ? double(seen) / facing : 0.0;
}

// A room: floor, a back wall 7 m away, a table, a bin and a pillar, and `people` people in any
// pose 2.6–4.5 m away, at least 0.8 m apart, inside the view. Without `walls`: a hall, the floor
// and the people only (the floor beyond max range invalid).
TruthScene RoomScene(uint64_t seed, int people, bool walls = true) {
  Rng rng(seed);
  TruthScene t;
  t.scene = WithFloor();
  if (walls) t.scene.planes.push_back({-Eigen::Vector3d::UnitX(), 7.0});
  synthetic::Object clutter;
  auto box = [&](Eigen::Vector3d c, Eigen::Vector3d size) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = c;
    clutter.boxes.push_back({X, size / 2});
  };
  box({6.0, rng.Uniform(-2, 2), 0.375}, {0.8, 1.2, 0.75});  // table
  box({5.0, rng.Uniform(-2, 2), 0.45}, {0.35, 0.35, 0.9});  // bin
  const double pillar_y = rng.Uniform(-2, 2);
  clutter.cylinders.push_back({{6.5, pillar_y, 0}, {6.5, pillar_y, 3.0}, 0.2});
  if (walls) t.scene.objects.push_back(clutter);
  std::vector<Eigen::Vector2d> placed;
  std::vector<Body> bodies;
  while (static_cast<int>(placed.size()) < people) {
    const double x = rng.Uniform(2.6, 4.5);
    const Eigen::Vector2d at(x, rng.Uniform(-0.4, 0.4) * x);
    if (std::any_of(placed.begin(), placed.end(), [&](const auto& p) { return (p - at).norm() < 0.8; }))
      continue;
    placed.push_back(at);
    BodyPose pose;
    pose.floor_W = at;
    pose.yaw_deg = rng.Uniform(0, 360);
    pose.lean_deg = rng.Uniform() < 0.5 ? 0 : rng.Uniform(0, 35);
    pose.lean_dir_deg = rng.Uniform(0, 360);
    pose.scale = rng.Uniform(0.9, 1.1);
    bodies.push_back(MakeBody(pose));
    t.scene.objects.push_back(bodies.back().object);
  }
  for (const Body& b : bodies) {
    t.heads_W.push_back(b.head_W);
    t.visible.push_back(VisibleShare(t.scene, b.head_W, b.object.spheres[0].r, SceneCamera()) >= 0.5);
  }
  return t;
}

render::SensorFrame Frame(const Cloud& cloud, const Eigen::Isometry3d& X_WC) {
  render::SensorFrame f;
  f.X_WC = X_WC;
  f.intrinsics = synthetic::Kinect();
  f.cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>();
  f.cloud->width = cloud.width;
  f.cloud->height = cloud.height;
  f.cloud->is_dense = false;
  for (const auto& p : cloud.points) {
    pcl::PointXYZRGB q;
    q.x = p.x, q.y = p.y, q.z = p.z;
    f.cloud->push_back(q);
  }
  f.cloud->width = cloud.width;
  f.cloud->height = cloud.height;
  return f;
}

TEST(HeadDetectorTest, CandidatesDoNotDependOnTheThreads) {
  // The voxel grid's two halves (split at a voxel boundary), the sections and the descriptors
  // run on `threads` threads; what they give is the same on one.
  const TruthScene t = RoomScene(21, 5);
  const Eigen::Isometry3d X_WC = SceneCamera();
  const Cloud cloud = synthetic::Render(t.scene, synthetic::Kinect(), X_WC, 1.0, 21);
  ExtractionConfig one, two;
  one.threads = 1;
  two.threads = 2;
  const Extraction a = ExtractHeadCandidates(cloud, ground_plane::UpInCamera(X_WC), one);
  const Extraction b = ExtractHeadCandidates(cloud, ground_plane::UpInCamera(X_WC), two);
  EXPECT_EQ(a.counts, b.counts);
  ASSERT_EQ(a.candidates.size(), b.candidates.size());
  for (size_t i = 0; i < a.candidates.size(); ++i) {
    EXPECT_EQ(a.candidates[i].vfh, b.candidates[i].vfh);
    EXPECT_EQ(a.candidates[i].head_C, b.candidates[i].head_C);
  }
}

TEST(ValidVoxelsTest, TwoHalvesGivePclsOnePassVoxels) {
  // Voxels are floor(x / leaf): x = 0 is a boundary, so no voxel holds points of both halves and
  // the halves give the voxels of one pass over the whole cloud, with the same centroids (up to
  // float sums taken in another order: 1e-5 m).
  const TruthScene t = RoomScene(22, 5);
  const Cloud cloud = synthetic::Render(t.scene, synthetic::Kinect(), SceneCamera(), 1.0, 22);
  auto by_voxel = [](const Cloud& c) {  // a centroid lies in its voxel
    std::map<std::array<int, 3>, Eigen::Vector3f> m;
    const float inv = 1.0f / 0.03f;
    for (const auto& p : c.points)
      m[{int(std::floor(p.x * inv)), int(std::floor(p.y * inv)), int(std::floor(p.z * inv))}] = p.getVector3fMap();
    return m;
  };
  int valid = 0;
  const Cloud halves = ValidVoxels(cloud, ExtractionConfig{}, &valid);
  const Cloud one_pass = Voxelise(cloud, 0.03);
  EXPECT_EQ(valid, std::count_if(cloud.begin(), cloud.end(), [](const auto& p) { return std::isfinite(p.z); }));
  const auto a = by_voxel(halves), b = by_voxel(one_pass);
  EXPECT_EQ(a.size(), halves.size());
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 10000u);
  for (const auto& [voxel, centroid] : a) {
    ASSERT_EQ(b.count(voxel), 1u);
    ASSERT_LT((centroid - b.at(voxel)).norm(), 1e-5);
  }
  // The left half comes first.
  EXPECT_LT(halves.front().x, 0);
  EXPECT_GE(halves.back().x, 0);
}

TEST(HeadDetectorTest, WithoutAModelItSaysSo) {
  HeadDetector detector;  // no model_path
  EXPECT_EQ(detector.name(), "head_vfh_svm");
  const TruthScene t = RoomScene(9, 2);
  const Eigen::Isometry3d X_WC = SceneCamera();
  const PerceptionOutput out =
      detector.Process(Frame(synthetic::Render(t.scene, synthetic::Kinect(), X_WC, 1.0, 9), X_WC), nullptr);
  EXPECT_TRUE(out.detections.empty());
  EXPECT_NE(out.health.why_nothing.find("no model"), std::string::npos) << out.health.why_nothing;
  EXPECT_GT(out.counts.at("candidates"), 0);
  EXPECT_EQ(Info().name, "head_vfh_svm");
  EXPECT_NE(Info().make(*Info().default_config()), nullptr);
}

// The samples of 12 rooms of 5 people (seeds 100–111) and the SVM trained on them, once.
const std::pair<std::vector<LabelledDescriptor>, HeadSvm>& RoomTraining() {
  static const auto trained = [] {
    const Eigen::Isometry3d X_WC = SceneCamera();
    std::vector<LabelledDescriptor> samples;
    for (uint64_t seed = 100; seed < 112; ++seed) {
      const TruthScene t = RoomScene(seed, 5);
      std::vector<Eigen::Vector3d> heads_C;
      for (const auto& h : t.heads_W) heads_C.push_back(X_WC.inverse() * h);
      const auto s = CutTrainingSamples(synthetic::Render(t.scene, synthetic::Kinect(), X_WC, 1.0, seed),
                                        ground_plane::UpInCamera(X_WC), heads_C, ExtractionConfig{});
      samples.insert(samples.end(), s.begin(), s.end());
    }
    SvmTraining training;
    training.k_fold = 5;
    HeadSvm svm = HeadSvm::Train(samples, training);
    return std::make_pair(std::move(samples), std::move(svm));
  }();
  return trained;
}

// A detector of that SVM, through its model file.
HeadDetector RoomTrainedDetector() {
  const fs::path path =
      fs::temp_directory_path() / ("head_detector_rooms_" + std::to_string(::getpid()) + ".yml");
  RoomTraining().second.Save(path);
  HeadDetectorConfig config;
  config.model_path = path.string();
  HeadDetector detector(config);
  fs::remove(path);
  return detector;
}

// Mean stage times over `scenes` (the last of three runs of each frame: warm buffers), printed.
void PrintStageTimes(const char* what, HeadDetector& detector, const std::vector<TruthScene>& scenes) {
  std::map<std::string, double> ms;
  std::map<std::string, int> counts;
  for (size_t k = 0; k < scenes.size(); ++k) {
    const render::SensorFrame frame =
        Frame(synthetic::Render(scenes[k].scene, synthetic::Kinect(), SceneCamera(), 1.0, 300 + k), SceneCamera());
    PerceptionOutput out;
    for (int repeat = 0; repeat < 3; ++repeat) out = detector.Process(frame, nullptr);
    for (const auto& [stage, t] : out.stage_ms) ms[stage] += t / scenes.size();
    for (const auto& [name, n] : out.counts) counts[name] += n / static_cast<int>(scenes.size());
  }
  double sum = 0;
  std::printf("%s, 640 x 480, mean of %zu frames:\n", what, scenes.size());
  for (const char* stage : {"voxel", "ground", "clusters", "slices", "pca", "vfh", "svm", "merge"}) {
    std::printf("  %-9s %6.2f ms\n", stage, ms[stage]);
    sum += ms[stage];
  }
  std::printf("  total     %6.2f ms (%.0f frames/s)\n ", sum, 1000.0 / sum);
  for (const auto& [name, n] : counts) std::printf(" %s %d", name.c_str(), n);
  std::printf("\n");
}

TEST(HeadDetectorTest, FindsPeopleInRooms) {
  // The paper reports an equal error rate of 88 % on KTP (Table I). Trained on 12 rooms, the
  // method is expected to find at least 80 % of the people whose head is at least half in view
  // in 4 further rooms (a detection within 0.15 m of the head centre, the paper's criterion,
  // Sec. IV), with at most a fifth of its detections near no head. Floor point and height
  // follow from the head centre and the floor (horizontal here; within 5 cm: the RANSAC plane's
  // normal is off vertical by up to ~1.5° when the far floor carries 10 cm depth steps).
  HeadDetector detector = RoomTrainedDetector();
  const std::vector<LabelledDescriptor>& train = RoomTraining().first;
  const Eigen::Isometry3d X_WC = SceneCamera();
  int people = 0, found = 0, detections = 0, false_alarms = 0;
  for (uint64_t seed = 200; seed < 204; ++seed) {
    const TruthScene t = RoomScene(seed, 5);
    const PerceptionOutput out = detector.Process(
        Frame(synthetic::Render(t.scene, synthetic::Kinect(), X_WC, 1.0, seed), X_WC), nullptr);
    for (const char* stage : {"voxel", "ground", "clusters", "slices", "pca", "vfh", "svm", "merge"})
      EXPECT_EQ(out.stage_ms.count(stage), 1u) << stage;
    ASSERT_TRUE(out.ground_C.has_value());
    std::vector<bool> near_head(out.detections.size(), false), used(out.detections.size(), false);
    for (size_t h = 0; h < t.heads_W.size(); ++h) {
      bool matched = false;
      for (size_t i = 0; i < out.detections.size(); ++i) {
        if ((*out.detections[i].head_W - t.heads_W[h]).norm() > 0.15) continue;
        near_head[i] = true;
        if (!matched && !used[i]) used[i] = matched = true;
      }
      if (t.visible[h]) people++, found += matched;
    }
    for (size_t i = 0; i < out.detections.size(); ++i) {
      const Detection& d = out.detections[i];
      EXPECT_GE(d.score, 0.5);
      EXPECT_LE(d.score, 1.0);
      EXPECT_NEAR(d.height_m, d.head_W->z(), 0.05);
      EXPECT_LT((d.p_W - d.head_W->head<2>()).norm(), 0.05);
      // The head section's box (the paper's "detected bounding box", Sec. IV), in the frame of
      // its last alignment, holds its centroid and is a head's, not the upper body's (0.9 m) or
      // the person's: across the view at most the 0.25 m head crop plus a voxel (the alignment
      // after the crop turns it a little), no side over 0.5 m (the 0.35 m crop, turned by up to
      // ~30° by the last alignment, reaches 0.46 m).
      ASSERT_TRUE(d.head_box_W.has_value());
      EXPECT_LT(d.head_box_W->DistanceTo(*d.head_W), 1e-9);
      EXPECT_LE(d.head_box_W->half_m.x(), 0.25 / 2 + 0.03);
      EXPECT_LE(d.head_box_W->half_m.maxCoeff(), 0.25);
      EXPECT_GT(d.head_box_W->half_m.minCoeff(), 0.0);
      false_alarms += !near_head[i];
    }
    detections += static_cast<int>(out.detections.size());
  }
  std::printf("rooms: %d of %d people in view found, %d of %d detections near no head "
              "(trained on %zu samples, %d heads)\n",
              found, people, false_alarms, detections, train.size(), Count(train, +1));
  EXPECT_GE(found, 0.8 * people);
  EXPECT_LE(false_alarms, 0.2 * detections);
}

TEST(HeadDetectorTest, PrintsStageTimes) {
  // Prints only (no timing is asserted): the rooms above (a wall 7 m away fills the back of the
  // view: every pixel valid) and halls (the floor and 5 people only). Under AddressSanitizer the
  // times mean nothing: skipped.
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "times under AddressSanitizer mean nothing";
#endif
  HeadDetector detector = RoomTrainedDetector();
  std::vector<TruthScene> rooms, halls;
  for (uint64_t seed = 200; seed < 204; ++seed) {
    rooms.push_back(RoomScene(seed, 5));
    halls.push_back(RoomScene(seed, 5, false));
  }
  PrintStageTimes("rooms", detector, rooms);
  PrintStageTimes("halls", detector, halls);
}

}  // namespace
}  // namespace crowdbench::perception::head_detector


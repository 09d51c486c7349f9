#include "perception/ground_plane/ground_plane.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/rng.h"

namespace crowdbench::perception::ground_plane {
namespace {

TEST(GroundPlaneTest, RecoversTiltedNoisyFloor) {
  // Floor seen by a camera pitched 20° down at 1.2 m, with 1 cm noise and clutter above it.
  const double pitch = -20.0 * M_PI / 180.0;
  const Eigen::Vector3d up_C(0, -std::cos(pitch), std::sin(pitch));  // world +z in C (y down)
  const Eigen::Vector3d n_true = up_C.normalized();
  Rng rng(3);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  // Any point p with n·p + 1.2 = 0 lies on the floor.
  const Eigen::Vector3d e1 = Eigen::Vector3d::UnitX(), e2 = n_true.cross(e1).normalized();
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector3d p = -1.2 * n_true + rng.Uniform(-3, 3) * e1 + rng.Uniform(-5, 5) * e2 +
                              rng.Normal(0, 0.01) * n_true;
    cloud.push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  for (int i = 0; i < 1500; ++i) {
    const Eigen::Vector3d p = -1.2 * n_true + rng.Uniform(-1, 1) * e1 + rng.Uniform(-1, 1) * e2 +
                              rng.Uniform(0.2, 1.8) * n_true;
    cloud.push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  const auto plane = FitGroundPlane(cloud, up_C, GroundPlaneConfig{});
  ASSERT_TRUE(plane.has_value());
  const double angle_deg =
      std::acos(std::min(1.0, plane->coefficients_C.head<3>().dot(n_true))) * 180.0 / M_PI;
  EXPECT_LT(angle_deg, 1.0);
  EXPECT_NEAR(plane->coefficients_C[3], 1.2, 0.02);
  // A wall (normal horizontal) is not taken for the floor.
  pcl::PointCloud<pcl::PointXYZ> wall;
  for (int i = 0; i < 2000; ++i)
    wall.push_back(pcl::PointXYZ(rng.Uniform(-2, 2), rng.Uniform(-1, 1), 4.0f));
  EXPECT_FALSE(FitGroundPlane(wall, up_C, GroundPlaneConfig{}).has_value());
}

}  // namespace
}  // namespace crowdbench::perception::ground_plane

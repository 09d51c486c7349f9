#include "perception/crowd_flow/ground_plane_average.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "common/error.h"
#include "common/rng.h"

namespace crowdbench::perception::crowd_flow {
namespace {

constexpr double kDeg = M_PI / 180;

// A camera 1.2 m above a ramp tilted 5° (about world y), looking along world +x and pitched 15°
// down; optical axes (x right, y down, z forward). The ramp passes through the world origin,
// below the camera.
struct RampScene {
  Eigen::Matrix3d R_WC;
  Eigen::Vector3d c_W{0, 0, 1.2};
  Eigen::Vector3d n_W{std::sin(5 * kDeg), 0, std::cos(5 * kDeg)};
  RampScene() {
    const Eigen::Vector3d z(std::cos(15 * kDeg), 0, -std::sin(15 * kDeg)), x(0, -1, 0);
    R_WC.col(0) = x;
    R_WC.col(1) = z.cross(x);
    R_WC.col(2) = z;
  }
  Eigen::Vector3d up_C() const { return R_WC.transpose() * Eigen::Vector3d::UnitZ(); }
  // The true plane in C: n_C·p + d = 0, d = n_W·c_W.
  Eigen::Vector4d plane_C() const {
    Eigen::Vector4d p;
    p.head<3>() = R_WC.transpose() * n_W;
    p[3] = n_W.dot(c_W);
    return p;
  }
  // 4000 floor points with 1 cm noise along the normal, 1500 clutter points 0.2–1.8 m above
  // the floor (people), a few NaNs.
  pcl::PointCloud<pcl::PointXYZ> Frame(uint64_t seed) const {
    Rng rng(seed);
    pcl::PointCloud<pcl::PointXYZ> cloud;
    auto add = [&](double x, double y, double h) {
      const Eigen::Vector3d on_ramp(x, y, -x * std::tan(5 * kDeg));
      const Eigen::Vector3d p_C = R_WC.transpose() * (on_ramp + h * n_W - c_W);
      cloud.push_back(pcl::PointXYZ(p_C.x(), p_C.y(), p_C.z()));
    };
    for (int i = 0; i < 4000; ++i) add(rng.Uniform(1, 6), rng.Uniform(-3, 3), rng.Normal(0, 0.01));
    for (int i = 0; i < 1500; ++i) {
      const int person = static_cast<int>(rng.Uniform() * 6);
      add(2 + 0.6 * person + rng.Normal(0, 0.1), -1.5 + 0.5 * person + rng.Normal(0, 0.1),
          rng.Uniform(0.2, 1.8));
    }
    for (int i = 0; i < 20; ++i) cloud.push_back(pcl::PointXYZ(NAN, NAN, NAN));
    return cloud;
  }
};

double AngleDeg(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  return std::acos(std::clamp(a.head<3>().normalized().dot(b.head<3>().normalized()), -1.0, 1.0)) /
         kDeg;
}

TEST(GroundPlaneAverageTest, RecoversNoisyTiltedFloorWithinOneDegree) {
  const RampScene scene;
  const Eigen::Vector4d gt = scene.plane_C();
  GroundPlaneAverager avg;  // defaults: 10 samples, max tilt 10°, 3 cm voxels
  std::optional<Eigen::Vector4d> plane;
  for (int frame = 0; frame < 10; ++frame) {
    EXPECT_FALSE(avg.settled());
    plane = avg.Update(scene.Frame(100 + frame), scene.up_C());
    ASSERT_TRUE(plane.has_value());
    // Each single estimate is already close; the mean so far is reported meanwhile.
    EXPECT_LT(AngleDeg(*plane, gt), 1.0);
  }
  EXPECT_TRUE(avg.settled());
  EXPECT_EQ(avg.fits_run(), 10);
  EXPECT_LT(AngleDeg(*plane, gt), 1.0);
  EXPECT_NEAR((*plane)[3], gt[3], 0.02);  // 1.2 cos 5° = 1.1954 m
  EXPECT_NEAR(plane->head<3>().norm(), 1.0, 1e-12);
  std::printf("[ result ] averaged plane: %.3f° from the truth, d = %.4f m (truth %.4f m)\n",
              AngleDeg(*plane, gt), (*plane)[3], gt[3]);
  // Settled: no more RANSAC runs, the plane is kept.
  const Eigen::Vector4d kept = *plane;
  for (int frame = 0; frame < 5; ++frame) EXPECT_EQ(*avg.Update(scene.Frame(frame), scene.up_C()), kept);
  EXPECT_EQ(avg.fits_run(), 10);
}

TEST(GroundPlaneAverageTest, InvalidFramesDoNotCountAndRefresh) {
  const RampScene scene;
  GroundPlaneAverageConfig config;
  config.samples = 3;
  config.refresh_every_frames = 4;
  GroundPlaneAverager avg(config);
  // A frame with only a wall (normal horizontal): no valid fit, nothing reported yet.
  pcl::PointCloud<pcl::PointXYZ> wall;
  Rng rng(1);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p_W(3.0 + rng.Normal(0, 0.01), rng.Uniform(-2, 2), rng.Uniform(0.2, 2.0));
    const Eigen::Vector3d p_C = scene.R_WC.transpose() * (p_W - scene.c_W);
    wall.push_back(pcl::PointXYZ(p_C.x(), p_C.y(), p_C.z()));
  }
  EXPECT_FALSE(avg.Update(wall, scene.up_C()).has_value());
  EXPECT_EQ(avg.round_samples(), 0);
  // Three valid frames (one wall frame in between, not counted) settle it.
  EXPECT_TRUE(avg.Update(scene.Frame(1), scene.up_C()).has_value());
  EXPECT_TRUE(avg.Update(wall, scene.up_C()).has_value());  // the plane so far is kept
  EXPECT_EQ(avg.round_samples(), 1);
  avg.Update(scene.Frame(2), scene.up_C());
  EXPECT_FALSE(avg.settled());
  avg.Update(scene.Frame(3), scene.up_C());
  EXPECT_TRUE(avg.settled());
  EXPECT_EQ(avg.fits_run(), 5);
  // Three frames without fitting, the fourth starts a new round of three.
  for (int k = 0; k < 3; ++k) avg.Update(scene.Frame(10 + k), scene.up_C());
  EXPECT_EQ(avg.fits_run(), 5);
  avg.Update(scene.Frame(20), scene.up_C());
  EXPECT_EQ(avg.fits_run(), 6);
  EXPECT_EQ(avg.round_samples(), 1);
  avg.Update(scene.Frame(21), scene.up_C());
  avg.Update(scene.Frame(22), scene.up_C());
  EXPECT_EQ(avg.round_samples(), 0);  // round complete, plane replaced
  EXPECT_EQ(avg.fits_run(), 8);
  EXPECT_LT(AngleDeg(*avg.plane_C(), scene.plane_C()), 1.0);
}

TEST(GroundPlaneAverageTest, HeightPrefilterAndAverage) {
  const RampScene scene;
  GroundPlaneAverageConfig config;
  config.sensor_height_m = 1.2;  // the pass-through below the expected floor + 0.3 m
  GroundPlaneAverager avg(config);
  std::optional<Eigen::Vector4d> plane;
  for (int frame = 0; frame < 10; ++frame) plane = avg.Update(scene.Frame(200 + frame), scene.up_C());
  ASSERT_TRUE(plane && avg.settled());
  EXPECT_LT(AngleDeg(*plane, scene.plane_C()), 1.0);
  // AveragePlanes: mean normal renormalised, mean d.
  const Eigen::Vector4d a(0, 0, 1, 1), b(std::sin(0.1), 0, std::cos(0.1), 2);
  const Eigen::Vector4d m = AveragePlanes({a, b});
  EXPECT_NEAR(m.head<3>().norm(), 1.0, 1e-12);
  EXPECT_NEAR(std::atan2(m.x(), m.z()), 0.05, 1e-12);
  EXPECT_NEAR(m[3], 1.5, 1e-12);
  EXPECT_THROW(AveragePlanes({}), Error);
}

}  // namespace
}  // namespace crowdbench::perception::crowd_flow

// The Kinect v1 model on synthetic depth: range limits, lattice, noise level, determinism.
#include <gtest/gtest.h>

#include <cmath>

#include "render/depth_sensor.h"

namespace crowdbench::render {
namespace {

const Intrinsics kK = Intrinsics::FromFovy(45.6, 640, 480);

cv::Mat Flat(double z) { return cv::Mat(480, 640, CV_32F, cv::Scalar(z)); }

TEST(DepthSensorTest, IdealModelCopiesDepthExactly) {
  DepthSensorConfig c;
  c.model = DepthModel::kIdeal;
  DepthSensor s(c, kK);
  cv::Mat ideal = Flat(2.345), depth, why;
  ideal.at<float>(10, 10) = 9.0f;
  s.Apply(ideal, 0, &depth, &why);
  EXPECT_EQ(cv::norm(ideal, depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::countNonZero(why), 0);
}

TEST(DepthSensorTest, RangeLimitsMarkReasons) {
  DepthSensorConfig c;
  DepthSensor s(c, kK);
  cv::Mat ideal = Flat(2.0), depth, why;
  ideal.row(0).setTo(0.3);
  ideal.row(1).setTo(7.0);
  s.Apply(ideal, 0, &depth, &why);
  EXPECT_EQ(why.at<uint8_t>(0, 5), static_cast<uint8_t>(InvalidReason::kTooNear));
  EXPECT_EQ(why.at<uint8_t>(1, 5), static_cast<uint8_t>(InvalidReason::kTooFar));
  EXPECT_EQ(depth.at<float>(0, 5), 0.0f);
  EXPECT_EQ(depth.at<float>(1, 5), 0.0f);
  EXPECT_EQ(why.at<uint8_t>(2, 5), 0);
  EXPECT_GT(depth.at<float>(2, 5), 1.8f);
}

TEST(DepthSensorTest, DepthFallsOnDisparityLattice) {
  DepthSensorConfig c;
  DepthSensor s(c, kK);
  cv::Mat depth, why;
  s.Apply(Flat(3.0), 4, &depth, &why);
  const double bf = c.kinect_v1.baseline_m * kK.fx;
  for (int i = 0; i < 2000; ++i) {
    const float z = depth.at<float>(i / 640, i % 640);
    const double steps = bf / z / c.kinect_v1.disparity_step_px;
    EXPECT_NEAR(steps, std::round(steps), 1e-3) << z;
  }
  // Step at 3 m: 1/8 px × z² / (b f) ≈ 2.63 cm (≈ 2.85e-3 z² at f = 571 px... with b = 7.5 cm).
  EXPECT_NEAR(s.QuantisationStep(3.0), 0.125 * 9.0 / bf, 1e-12);
  EXPECT_NEAR(s.QuantisationStep(3.0), 0.0263, 0.0005);
}

TEST(DepthSensorTest, AxialNoiseMatchesNguyenWithoutQuantisation) {
  DepthSensorConfig c;
  c.kinect_v1.quantisation = false;
  DepthSensor s(c, kK);
  for (double z : {1.0, 2.0, 3.0, 4.0}) {
    cv::Mat depth, why;
    s.Apply(Flat(z), 1, &depth, &why);
    cv::Scalar mean, sd;
    cv::meanStdDev(depth, mean, sd);
    const double expected = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
    EXPECT_NEAR(sd[0], expected, 0.03 * expected) << "z=" << z;
    EXPECT_NEAR(mean[0], z, 0.01 * expected) << "z=" << z;
  }
}

TEST(DepthSensorTest, SameSeedSameNoiseOtherSeedOtherNoise) {
  DepthSensorConfig c;
  DepthSensor a(c, kK);
  c.seed = 2;
  DepthSensor b(c, kK);
  cv::Mat d1, d2, d3, d4, why;
  a.Apply(Flat(2.5), 3, &d1, &why);
  a.Apply(Flat(2.5), 3, &d2, &why);
  b.Apply(Flat(2.5), 3, &d3, &why);
  a.Apply(Flat(2.5), 4, &d4, &why);
  EXPECT_EQ(cv::norm(d1, d2, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(d1, d3, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(d1, d4, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace crowdbench::render

// Depth registered into the colour camera: the border where the IR camera does not see, and the
// parallax gap behind a near surface, against the geometry of two pinhole cameras.
#include "render/registration.h"

#include <gtest/gtest.h>

#include <cmath>

#include "render/depth_sensor.h"

namespace crowdbench::render {
namespace {

// OpenNI's registered 640 × 480 (f = 525 px) and the IR camera (f ≈ 571 px), the colour camera
// 2.5 cm along +x.
const Intrinsics kIr = Intrinsics::FromFovy(45.6, 640, 480);
const Intrinsics kColor = Intrinsics::FromFovy(49.1, 640, 480);
constexpr double kOffset_m = 0.025;

struct Registered {
  cv::Mat depth, why;
};
Registered Register(const cv::Mat& ir_depth) {
  const cv::Mat reason(ir_depth.size(), CV_8U, cv::Scalar(0));
  Registered r;
  RegisterDepth(ir_depth, reason, ir_depth, kIr, kColor, kOffset_m, &r.depth, &r.why);
  return r;
}

// A wall at 2 m filling the IR image: the colour pixels whose ray meets the wall inside the IR
// camera's view get its depth, exactly; the rest are the registration border. Colour column u
// sees x = (u − c) z / f_c, which the IR camera sees at u' = f_ir (x + offset) / z + c; u' must
// round into [0, 639].
TEST(RegistrationTest, AWallFillsAllButTheBorder) {
  constexpr double z = 2.0;
  const Registered r = Register(cv::Mat(480, 640, CV_32F, cv::Scalar(z)));
  auto seen = [](double u) {
    const double x = (u - kColor.cx) * z / kColor.fx, u_ir = kIr.fx * (x + kOffset_m) / z + kIr.cx;
    return u_ir > -0.5 && u_ir < 639.5;
  };
  int expected_left = 0, expected_right = 639;
  while (!seen(expected_left)) ++expected_left;
  while (!seen(expected_right)) --expected_right;
  const cv::Mat row = r.depth.row(240);
  int left = 0, right = 639;
  while (row.at<float>(0, left) == 0.0f) ++left;
  while (row.at<float>(0, right) == 0.0f) --right;
  EXPECT_NEAR(left, expected_left, 1);
  EXPECT_NEAR(right, expected_right, 1);
  // 26 px a side for the narrower IR view (320 (1 − 525 / 571)), moved by f_c offset / z = 6.6 px.
  EXPECT_GT(left, 15);
  EXPECT_GT(639 - right, 30);
  for (int u = left; u <= right; ++u) EXPECT_EQ(row.at<float>(0, u), static_cast<float>(z)) << u;
  EXPECT_EQ(r.why.at<uint8_t>(240, left - 1), static_cast<uint8_t>(InvalidReason::kRegistration));
}

// A box at 1 m before a wall at 3 m: the colour camera, 2.5 cm to the right, sees
// f_c · offset · (1/1 − 1/3) = 8.75 px of wall right of the box that the IR camera cannot, and
// nothing new on the left.
TEST(RegistrationTest, ParallaxOpensAGapRightOfANearSurface) {
  cv::Mat ir(480, 640, CV_32F, cv::Scalar(3.0f));
  ir.colRange(250, 400).setTo(1.0f);
  const Registered r = Register(ir);
  const double gap_px = kColor.fx * kOffset_m * (1.0 - 1.0 / 3.0);
  int box_left = -1, box_right = -1, gap = 0, left_gap = 0;
  for (int u = 0; u < 640; ++u) {
    const float z = r.depth.at<float>(240, u);
    if (z == 1.0f) box_right = u, box_left = box_left < 0 ? u : box_left;
  }
  ASSERT_GT(box_left, 0);
  for (int u = box_right + 1; u < 640 && r.depth.at<float>(240, u) == 0.0f; ++u) ++gap;
  for (int u = box_left - 1; u >= 0 && r.depth.at<float>(240, u) == 0.0f; --u) ++left_gap;
  EXPECT_NEAR(gap, gap_px, 1.0);
  EXPECT_EQ(left_gap, 0);
  EXPECT_EQ(r.why.at<uint8_t>(240, box_right + 1), static_cast<uint8_t>(InvalidReason::kRegistration));
}

// The Kinect v2's 512 × 424 IR image (f = 365.5 px) registered into its 960 × 540 colour camera
// (f = 540.7 px), 5.2 cm along +x: the colour camera sees 1.48 × finer, and each IR pixel covers
// every colour pixel whose centre its footprint holds, so the wall leaves no hole inside the IR
// camera's view; beside it the colour camera's wider view (84° against 70° across) has a border
// on both sides, and the IR camera's taller view covers every row.
TEST(RegistrationTest, AFinerColourCameraIsFilledWithoutHoles) {
  const Intrinsics ir = Intrinsics::FromFovy(60.22, 512, 424);
  const Intrinsics color = Intrinsics::FromFovy(2.0 * std::atan(270.0 / 540.7) * 180.0 / M_PI, 960, 540);
  const cv::Mat wall(424, 512, CV_32F, cv::Scalar(2.0f)), reason(424, 512, CV_8U, cv::Scalar(0));
  cv::Mat depth, why;
  RegisterDepth(wall, reason, wall, ir, color, 0.052, &depth, &why);
  int left = 0, right = 959;
  while (depth.at<float>(270, left) == 0.0f) ++left;
  while (depth.at<float>(270, right) == 0.0f) --right;
  // The IR view's edges, x/z = ±256 / 365.5, seen from 5.2 cm to the right at 2 m.
  const double x_lo = -256.0 / 365.5 * 2.0 - 0.052, x_hi = 256.0 / 365.5 * 2.0 - 0.052;
  EXPECT_NEAR(left, color.fx * x_lo / 2.0 + color.cx, 1.0);
  EXPECT_NEAR(right, color.fx * x_hi / 2.0 + color.cx, 1.0);
  EXPECT_GT(left, 60);
  const cv::Mat inside = depth.colRange(left, right + 1);
  EXPECT_EQ(cv::countNonZero(inside == 0.0f), 0);
  EXPECT_EQ(cv::countNonZero(inside != 2.0f), 0);
}

// An invalid IR pixel keeps its reason where it lands (by its ideal depth).
TEST(RegistrationTest, InvalidPixelsKeepTheirReason) {
  cv::Mat ir(480, 640, CV_32F, cv::Scalar(2.0f)), reason(480, 640, CV_8U, cv::Scalar(0));
  const cv::Mat ideal = ir.clone();
  ir.colRange(300, 340).setTo(0.0f);
  reason.colRange(300, 340).setTo(static_cast<uint8_t>(InvalidReason::kShadow));
  cv::Mat depth, why;
  RegisterDepth(ir, reason, ideal, kIr, kColor, kOffset_m, &depth, &why);
  int shadow = 0;
  for (int u = 0; u < 640; ++u) shadow += why.at<uint8_t>(240, u) == static_cast<uint8_t>(InvalidReason::kShadow);
  // 40 IR columns at 525 / 571 of the width.
  EXPECT_NEAR(shadow, 40 * kColor.fx / kIr.fx, 1.5);
}

}  // namespace
}  // namespace crowdbench::render

#include "perception/crowd_flow/lab_fill.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "common/error.h"
#include "common/rng.h"
#include "common/stopwatch.h"

namespace crowdbench::perception::crowd_flow {
namespace {

// A 7 × 7 image around an invalid black pixel at (3, 3). The background is valid, blue and far
// in colour. Near black there are, within k = 2:
//   (2, 2) dark red  BGR (0, 0, 30),   depth 1 m — nearer in BGR (distance 30),
//   (4, 4) dark grey BGR (25, 25, 25), depth 2 m — nearer in L*a*b* (ΔE ≈ 8.7 vs ≈ 12),
//   (5, 5) the same grey, depth 9 m   — equal colour, farther away: loses the tie,
//   (3, 4) black but depth 0, (2, 3) black but depth NaN — exact colour, invalid: skipped;
// and at (0, 0), 3 px away, black with depth 3 m: outside k = 2, the winner for k = 3.
struct Scene {
  cv::Mat depth = cv::Mat(7, 7, CV_32FC1, cv::Scalar(5.0f));
  cv::Mat bgr = cv::Mat(7, 7, CV_8UC3, cv::Scalar(200, 0, 0));
  Scene() {
    auto put = [&](int r, int c, cv::Vec3b colour, float d) {
      bgr.at<cv::Vec3b>(r, c) = colour;
      depth.at<float>(r, c) = d;
    };
    put(3, 3, {0, 0, 0}, 0.0f);
    put(2, 2, {0, 0, 30}, 1.0f);
    put(4, 4, {25, 25, 25}, 2.0f);
    put(5, 5, {25, 25, 25}, 9.0f);
    put(3, 4, {0, 0, 0}, 0.0f);
    put(2, 3, {0, 0, 0}, std::nanf(""));
    put(0, 0, {0, 0, 0}, 3.0f);
  }
};

TEST(LabFillTest, PicksTheNearestColourInLab) {
  const Scene s;
  const cv::Mat lab = BgrToLab(s.bgr);
  // CIE units: black L* = 0; the grey L* = 8.74 (sRGB 25 → Y = 0.0097), to within OpenCV's 8-bit
  // conversion (one step 0.39, 9.02 here).
  EXPECT_NEAR(lab.at<cv::Vec3f>(3, 3)[0], 0.0, 1e-3);
  EXPECT_NEAR(lab.at<cv::Vec3f>(4, 4)[0], 8.74, 0.4);
  const auto m = FindLabNeighbour(s.depth, lab, 3, 3, 2);
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->row, 4);
  EXPECT_EQ(m->col, 4);
  EXPECT_FLOAT_EQ(m->depth_m, 2.0f);
  EXPECT_NEAR(m->delta_e, 8.74, 0.4);
  // The test discriminates: by BGR distance the red pixel would have won.
  auto bgr_dist = [&](int r, int c) {
    const cv::Vec3f d = cv::Vec3f(s.bgr.at<cv::Vec3b>(r, c)) - cv::Vec3f(s.bgr.at<cv::Vec3b>(3, 3));
    return std::sqrt(d.dot(d));
  };
  EXPECT_LT(bgr_dist(2, 2), bgr_dist(4, 4));
  // A wider window reaches the exact match at (0, 0).
  const auto wide = FindLabNeighbour(s.depth, lab, 3, 3, 3);
  ASSERT_TRUE(wide.has_value());
  EXPECT_EQ(wide->row, 0);
  EXPECT_EQ(wide->col, 0);
  EXPECT_FLOAT_EQ(wide->depth_m, 3.0f);
  EXPECT_NEAR(wide->delta_e, 0.0, 1e-4);
}

TEST(LabFillTest, NoValidNeighbour) {
  cv::Mat depth(7, 7, CV_32FC1, cv::Scalar(0.0f));
  cv::Mat bgr(7, 7, CV_8UC3, cv::Scalar(10, 20, 30));
  depth.at<float>(0, 6) = 1.5f;  // the only valid pixel, 3 rows and 3 columns from (3, 3)
  const cv::Mat lab = BgrToLab(bgr);
  EXPECT_FALSE(FindLabNeighbour(depth, lab, 3, 3, 2).has_value());
  const auto m = FindLabNeighbour(depth, lab, 3, 3, 3);
  ASSERT_TRUE(m.has_value());
  EXPECT_FLOAT_EQ(m->depth_m, 1.5f);
}

TEST(LabFillTest, FillImage) {
  const Scene s;
  LabFillStats stats;
  for (int threads : {1, 2}) {
    const cv::Mat filled = FillInvalidDepth(s.depth, s.bgr, 2, 1, threads, &stats);
    EXPECT_EQ(stats.invalid, 3);
    EXPECT_EQ(stats.filled, 3);
    EXPECT_FLOAT_EQ(filled.at<float>(3, 3), 2.0f);
    // (3, 4) and (2, 3) are black too; their donors are among the originally valid pixels only.
    EXPECT_FLOAT_EQ(filled.at<float>(2, 3), 2.0f);  // (0, 0) is 3 columns off: the grey wins
    EXPECT_FLOAT_EQ(filled.at<float>(3, 4), 2.0f);  // the grey at (4, 4), next to it
    EXPECT_FLOAT_EQ(filled.at<float>(1, 1), 5.0f);  // valid pixels untouched
    EXPECT_FLOAT_EQ(s.depth.at<float>(3, 3), 0.0f);  // input untouched
  }
  // On a step-2 grid (even rows and columns, Alg. 1's every n-th pixel) none of the three
  // invalid pixels is visited: nothing is filled.
  const cv::Mat sparse = FillInvalidDepth(s.depth, s.bgr, 2, 2, 2, &stats);
  EXPECT_EQ(stats.invalid, 0);
  EXPECT_TRUE(std::isnan(sparse.at<float>(2, 3)));
  EXPECT_THROW(FindLabNeighbour(s.depth, BgrToLab(s.bgr), 3, 3, 0), Error);
}

TEST(LabFillTest, TimingOnAKinectFrame) {
  // 640 × 480, a third of the depth invalid, Alg. 1's step 8 and a 7 × 7 window (k = 3).
  Rng rng(3);
  cv::Mat depth(480, 640, CV_32FC1), bgr(480, 640, CV_8UC3);
  for (int r = 0; r < depth.rows; ++r)
    for (int c = 0; c < depth.cols; ++c) {
      depth.at<float>(r, c) = rng.Uniform() < 1.0 / 3 ? 0.0f : static_cast<float>(rng.Uniform(1, 5));
      bgr.at<cv::Vec3b>(r, c) = cv::Vec3b(rng.Next() & 255, rng.Next() & 255, rng.Next() & 255);
    }
  LabFillStats stats;
  cv::Mat filled = FillInvalidDepth(depth, bgr, 3, 8, 2, &stats);  // warm-up (OpenCV's tables)
  std::vector<double> ms;
  for (int rep = 0; rep < 20; ++rep) {
    Stopwatch sw;
    FillInvalidDepth(depth, bgr, 3, 8, 2, &stats);
    ms.push_back(sw.ElapsedMs());
  }
  std::sort(ms.begin(), ms.end());
  Stopwatch sw;
  BgrToLab(bgr);
  const double full_ms = sw.ElapsedMs();
  std::printf("[ timing ] FillInvalidDepth 640x480, step 8, k 3, 20 runs: min %.2f ms, median "
              "%.2f ms (%d invalid, %d filled); BgrToLab of the whole frame: %.2f ms\n",
              ms[0], ms[10], stats.invalid, stats.filled, full_ms);
  EXPECT_GT(stats.invalid, 1000);
  EXPECT_EQ(stats.filled, stats.invalid);
  // Same donors as the per-pixel search on the full L*a*b* image.
  const cv::Mat full = BgrToLab(bgr);
  for (int r = 0; r < depth.rows; r += 8)
    for (int c = 0; c < depth.cols; c += 8)
      if (!ValidDepth(depth.at<float>(r, c))) {
        ASSERT_EQ(FindLabNeighbour(depth, full, r, c, 3)->depth_m, filled.at<float>(r, c));
      }
}

}  // namespace
}  // namespace crowdbench::perception::crowd_flow

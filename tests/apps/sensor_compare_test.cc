// `crowdbench sensor-compare`: its statistics on images built to give known answers, on the real
// frame in ../shared/data/real-depth (skipped when absent) against the figures measured on it,
// and its handling of bad input.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "apps/depth_stats.h"
#include "apps/sensor_compare.h"
#include "common/error.h"
#include "common/rng.h"
#include "tests/apps/shell.h"

namespace crowdbench::apps {
namespace {

namespace fs = std::filesystem;

// A box at 1 m (columns 200–399) before a wall at 3 m, with a 12 px invalid band left of the box
// and none right of it, and a 20 px invalid border on the left.
cv::Mat BoxBeforeWall() {
  cv::Mat z(480, 640, CV_32F, cv::Scalar(3.0f));
  z.colRange(200, 400).setTo(1.0f);
  z.colRange(188, 200).setTo(0.0f);
  z.colRange(0, 20).setTo(0.0f);
  return z;
}

TEST(SensorCompareTest, BandsOnEachSideOfAnEdge) {
  constexpr double kFocal_px = 570.0, kBaseline_m = 0.075;
  const EdgeStats e = Edges({BoxBeforeWall()}, kFocal_px, kBaseline_m);
  EXPECT_EQ(e.shadow_side_edges, 480);  // one per row, far surface on the left
  EXPECT_EQ(e.other_side_edges, 480);
  EXPECT_EQ(e.shadow_side_run_px, 12.0);
  // b f (1/1 − 1/3) = 28.5 px of geometry.
  EXPECT_NEAR(e.shadow_side_geometry, 12.0 / (kBaseline_m * kFocal_px * (1.0 - 1.0 / 3.0)), 1e-9);
  EXPECT_EQ(e.other_side_run_px, 0.0);
  EXPECT_EQ(e.other_side_clean_share, 1.0);
  EXPECT_EQ(e.flying_per_1000, 0.0);
}

TEST(SensorCompareTest, FlyingPixelsAndWhereTheyFall) {
  // Two surfaces at 1 and 3 m meeting at column 320; in every row one pixel between them, at
  // α = 0.1 in 200 rows, 0.5 in 100 rows, 0.9 in 180 rows: outer thirds 380, middle 100, so
  // (380 / 2) / 100 = 1.9 per third.
  cv::Mat z(480, 640, CV_32F, cv::Scalar(3.0f));
  z.colRange(0, 320).setTo(1.0f);
  for (int r = 0; r < 480; ++r) {
    const double alpha = r < 200 ? 0.1 : r < 300 ? 0.5 : 0.9;
    z.at<float>(r, 320) = static_cast<float>(1.0 + alpha * 2.0);
  }
  const EdgeStats e = Edges({z}, 570.0, 0.075);
  EXPECT_NEAR(e.flying_per_1000, 1000.0 * 480 / (480 * 640), 1e-9);
  EXPECT_NEAR(e.flying_outer_per_middle, 1.9, 1e-9);
}

TEST(SensorCompareTest, HolesByKind) {
  cv::Mat z = BoxBeforeWall();
  // 50 isolated one-pixel holes and one 3 x 3 hole (9 px: not isolated) inside the border.
  for (int k = 0; k < 50; ++k) z.at<float>(40 + 8 * k, 450 + (k % 5) * 30) = 0.0f;
  z(cv::Rect(500, 20, 3, 3)).setTo(0.0f);
  // One pixel against the border, column 20: it joins the border's edge, not isolated.
  z.at<float>(100, 20) = 0.0f;
  const HoleStats h = Holes(z);
  const double image = 640.0 * 480;
  EXPECT_NEAR(h.border_share, 20 * 480 / image, 1e-12);
  const double inside = 620.0 * 480, band = 12.0 * 480;
  EXPECT_NEAR(h.inside_invalid_share, (band + 50 + 9 + 1) / inside, 1e-12);
  EXPECT_NEAR(h.isolated_per_valid, 50.0 / (inside - band - 50 - 9 - 1), 1e-12);
  EXPECT_NEAR(h.invalid_share, (20 * 480 + band + 60) / image, 1e-12);
}

TEST(SensorCompareTest, RangeShares) {
  cv::Mat z(100, 100, CV_32F, cv::Scalar(2.0f));
  z.rowRange(0, 10).setTo(8.0f);  // 10 % beyond 6 m
  z.rowRange(90, 100).setTo(0.0f);  // invalid: not counted
  const RangeStats r = Range({z});
  EXPECT_NEAR(r.beyond_6m_share, 10.0 / 90.0, 1e-12);
  EXPECT_NEAR(r.median_m, 2.0, 1e-3);  // to the millimetre
  EXPECT_NEAR(r.p999_m, 8.0, 1e-3);
}

// White noise of σ on a tilted plane: the 15 × 15 px residual is σ √(1 − 3/225) (a plane's three
// parameters absorb three of the 225 degrees of freedom) and its neighbours uncorrelated; a
// 3-px running mean of the noise correlates neighbours at 2/3 (two of three terms shared).
TEST(SensorCompareTest, PatchNoiseOfKnownNoise) {
  constexpr double kSigma_m = 0.004;
  Rng rng(11);
  cv::Mat white(480, 630, CV_32F), smooth(480, 630, CV_32F);
  std::vector<double> draws(482 * 632);
  for (double& d : draws) d = rng.Normal();
  for (int r = 0; r < 480; ++r)
    for (int c = 0; c < 630; ++c) {
      const double plane = 1.6 + 0.0005 * c + 0.0005 * r;
      const double w = draws[r * 632 + c + 1];
      const double m = (draws[r * 632 + c] + draws[r * 632 + c + 1] + draws[r * 632 + c + 2]) / std::sqrt(3.0);
      white.at<float>(r, c) = static_cast<float>(plane + kSigma_m * w);
      smooth.at<float>(r, c) = static_cast<float>(plane + kSigma_m * m);
    }
  const std::vector<PatchBin> w = PatchNoise({white}), s = PatchNoise({smooth});
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].lo_m, 1.5);  // the plane lies at 1.6–2.16 m
  EXPECT_GT(w[0].patches, 100);
  EXPECT_NEAR(w[0].residual_m, kSigma_m * std::sqrt(1 - 3.0 / 225), 0.05 * kSigma_m);
  EXPECT_NEAR(w[0].correlation, 0.0, 0.05);
  EXPECT_NEAR(s[0].correlation, 2.0 / 3.0, 0.05);
}

// The real frame's figures, measured on it independently (its README and the sensor issue):
// NaN 22.2 % of the image; intrinsics fitting f = 525 px; about 10 % of the valid pixels beyond
// 6 m, the farthest at 9.8 m.
TEST(SensorCompareTest, RealFrameGivesItsPublishedFigures) {
  const fs::path real = "../shared/data/real-depth/five_people.pcd";
  if (!fs::exists(real)) GTEST_SKIP() << real << " is absent (the shared data folder)";
  const RecordedFrame f = ReadRecordedFrame(real);
  ASSERT_EQ(f.depth_m.cols, 640);
  ASSERT_EQ(f.depth_m.rows, 480);
  ASSERT_TRUE(f.focal_px.has_value());
  EXPECT_NEAR(*f.focal_px, 525.0, 2.0);
  EXPECT_NEAR(Holes(f.depth_m).invalid_share, 0.222, 0.001);
  const RangeStats r = Range({f.depth_m});
  EXPECT_NEAR(r.beyond_6m_share, 0.10, 0.01);
  EXPECT_NEAR(r.p999_m, 9.8, 0.1);
}

// The bench's matching scene, registered into its colour camera as the real cloud is, against
// the real frame: its border (13.8 % of the image: the IR camera's narrower view) comes out
// within 25 %. Beside silhouettes on the side away from the shadow the colour camera's parallax
// opens f_c · offset · (1/z_near − 1/z_far) px (up to 5 px for a person at 2 m before the end
// wall), so the mean invalid run there exceeds 1 px (real 1.9 px; unregistered, the bench has
// no border and 0.5 px there).
TEST(SensorCompareTest, RegisteredSceneHasTheRealFramesBorderAndParallax) {
  const fs::path real = "../shared/data/real-depth/five_people.pcd";
  if (!fs::exists(real)) GTEST_SKIP() << real << " is absent (the shared data folder)";
  SensorCompareOptions o;
  o.real = {real};
  o.scene = "configs/five_people.yaml";
  o.frames = 3;
  const SensorCompareResult r = RunSensorCompare(o);
  int found = 0;
  for (const CompareRow& row : r.rows) {
    if (row.measure.rfind("border", 0) == 0) {
      ++found;
      EXPECT_EQ(row.Verdict(), "close") << "real " << *row.real << ", bench " << *row.bench;
    }
    if (row.measure == "invalid run, other side, mean") {
      ++found;
      ASSERT_TRUE(row.bench.has_value());
      EXPECT_GT(*row.bench, 1.0);
    }
  }
  EXPECT_EQ(found, 2);
}

fs::path Scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "crowdbench_sensor_compare_test";
  fs::create_directories(dir);
  return dir / name;
}

// Each bad input gives one line naming the file, and the bench renders nothing for it.
TEST(SensorCompareTest, BadFramesAreNamed) {
  fs::remove_all(Scratch("").parent_path());
  auto message = [](const fs::path& p) {
    try {
      ReadRecordedFrame(p);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(Scratch("none.png")).find("no such file"), std::string::npos);
  const fs::path text = Scratch("text.png");
  std::ofstream(text) << "not an image\n";
  EXPECT_NE(message(text).find("not a PNG file"), std::string::npos);
  const fs::path eight = Scratch("eight.png");
  cv::imwrite(eight.string(), cv::Mat(4, 4, CV_8U, cv::Scalar(9)));
  EXPECT_NE(message(eight).find("not a 16-bit depth image"), std::string::npos);
  // A PNG whose header claims 100 000 × 100 000 px: refused before decoding.
  const fs::path huge = Scratch("huge.png");
  {
    cv::imwrite(huge.string(), cv::Mat(4, 4, CV_16U, cv::Scalar(1000)));
    std::fstream io(huge, std::ios::in | std::ios::out | std::ios::binary);
    const unsigned char big[8] = {0x00, 0x01, 0x86, 0xA0, 0x00, 0x01, 0x86, 0xA0};
    io.seekp(16);
    io.write(reinterpret_cast<const char*>(big), 8);
  }
  EXPECT_NE(message(huge).find("at most 4096 px a side"), std::string::npos) << message(huge);
  const fs::path flat = Scratch("flat.pcd");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.push_back({0.1f, 0.2f, 1.0f});
  cloud.push_back({0.2f, 0.2f, 1.0f});
  pcl::io::savePCDFileASCII(flat.string(), cloud);
  EXPECT_NE(message(flat).find("not an organised cloud"), std::string::npos);
  EXPECT_NE(message(Scratch("frame.tiff")).find("no such file"), std::string::npos);
  std::ofstream(Scratch("frame.tiff")) << "x";
  EXPECT_NE(message(Scratch("frame.tiff")).find("16-bit .png or an organised .pcd"), std::string::npos);
}

TEST(SensorCompareTest, CommandLineGivesOneLineAndWritesNothing) {
  const fs::path eight = Scratch("eight_cli.png"), out = Scratch("out_cli");
  cv::imwrite(eight.string(), cv::Mat(4, 4, CV_8U, cv::Scalar(9)));
  fs::remove_all(out);
  const testing::ShellResult r =
      testing::RunShell(std::string(CROWDBENCH_BINARY) + " sensor-compare " + eight.string() +
                        " --out " + out.string() + " 2>&1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(testing::Lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("not a 16-bit depth image"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace crowdbench::apps

// The sensor models on real renders: the calibration scenes of `crowdbench sensor-check` against
// the published formulas, the projector shadow against geometry, and the full frame path.
#include <gtest/gtest.h>

#include <cmath>

#include "apps/runner.h"
#include "apps/scenario.h"
#include "apps/sensor_check.h"
#include "render/frame_source.h"

namespace crowdbench::apps {
namespace {

class SensorCheckTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SensorCheckOptions o;
    o.wall_distances_m = {1.0, 1.4, 2.0, 3.0, 4.0};
    o.turned_distances_m = {2.0};
    o.boxes_m = {{1.0, 3.0}, {1.5, 4.0}};
    // The correlated noise has few independent samples per frame (cells of 32 px in a 64 px
    // region): 12 frames keep the spread's estimate within a few per cent.
    o.frames = 12;
    result_ = new SensorCheckResult(RunSensorCheck(o));
  }
  static void TearDownTestSuite() { delete result_; }
  static SensorCheckResult* result_;
};
SensorCheckResult* SensorCheckTest::result_ = nullptr;

// The bound: σ_z on a straight-on wall at 1–4 m within 15 % of the formula in use, with
// every effect of the model on; the output on the model's lattice.
TEST_F(SensorCheckTest, StraightOnWallNoiseAndStepMatchTheFormulas) {
  int rows = 0;
  for (const NoiseRow& n : result_->noise) {
    if (n.angle_deg != 0) continue;
    ++rows;
    EXPECT_NEAR(n.sigma_m, n.sigma_model_m, 0.15 * n.sigma_model_m) << n.model << " " << n.distance_m;
    EXPECT_NEAR(n.step_m, n.step_model_m, 0.05 * n.step_model_m) << n.model << " " << n.distance_m;
    EXPECT_NEAR(n.z_mean_m, n.distance_m, 2e-3);
    // Only the isolated holes are lost in the middle of a straight-on wall: the share kept is
    // 1 − their probability, within 4 binomial standard errors (64 × 64 px × the frames).
    const render::DropoutConfig holes = n.model == "kinect_v2" ? render::KinectV2Config().dropout
                                                                : render::KinectV1Config().dropout;
    const double p = holes.enabled ? holes.probability : 0.0;
    EXPECT_NEAR(n.valid_share, 1.0 - p, 4 * std::sqrt(p * (1 - p) / (64 * 64 * 12)) + 1e-9)
        << n.model << " " << n.distance_m;
  }
  EXPECT_EQ(rows, 10);  // v1 and v2 at 1, 1.4, 2, 3, 4 m
}

// Turned by 60°: the angle term (Nguyen's θ > 60° band, Fankhauser's θ term) in the formula;
// lateral noise adds on top for v1, as on a real sensor.
TEST_F(SensorCheckTest, TurnedWallsFollowTheAngleTerms) {
  int rows = 0;
  for (const NoiseRow& n : result_->noise) {
    if (n.angle_deg == 0) continue;
    ++rows;
    EXPECT_NEAR(n.sigma_axial_m, n.sigma_model_m, 0.15 * n.sigma_model_m)
        << n.model << " " << n.angle_deg;
    if (n.model == "kinect_v1" && n.angle_deg == 60) {
      EXPECT_GT(n.sigma_m, 1.1 * n.sigma_axial_m);
    }
  }
  EXPECT_EQ(rows, 4);
}

// The error is correlated in space as in real frames (sensor issue, measured on a Kinect v1
// frame of a torso at 1 m and a Kinect v2 frame of a wall at 1.4 m): the neighbour correlation
// and the 15 × 15 px plane residual within 25 % of the real figure. White noise (correlation
// ≈ 0, residual ≈ σ_z) fails both.
TEST_F(SensorCheckTest, TheErrorIsCorrelatedInSpaceLikeRealFrames) {
  int matched = 0;
  for (const RealFrameFigure& real : RealFrameFigures())
    for (const NoiseRow& n : result_->noise) {
      if (n.model != real.model || n.angle_deg != 0 || std::abs(n.distance_m - real.distance_m) > 1e-9)
        continue;
      ++matched;
      EXPECT_NEAR(n.neighbour_correlation, real.neighbour_correlation, 0.25 * real.neighbour_correlation)
          << n.model << " " << n.distance_m;
      if (real.patch_residual_m > 0) {
        EXPECT_NEAR(n.patch_residual_m, real.patch_residual_m, 0.25 * real.patch_residual_m) << n.model;
      }
    }
  EXPECT_EQ(matched, 2);
}

// Away from the shadow the edge is mostly clean, as on a real v1 (no invalid pixel across the
// edge in 68–73 % of rows): each box's middle rows over 12 frames are about 700 rows, the share
// known to ±1.7 %, so the bound is the real band widened by 3 of those. Losing every edge pixel
// on both sides (clean_side_edge_share 1, the rule before) gives 0.
// Holes where the geometry lets the sensor measure, against real frames: a v1 person at close
// range (0.60 % of the person, 2.6 % of its head), five_people's people at 1.8–3.1 m (0.05–0.53 %
// per person), a v2 wall's corners (15–33 %); each within 25 % of the figure or range. Without
// the hair's own holes the head gets 0.7 %; without the v2's fall-off the corners none.
TEST_F(SensorCheckTest, HolesMatchRealFrames) {
  int compared = 0;
  for (const RealHoleFigure& real : RealHoleFigures()) {
    if (!real.not_comparable.empty()) continue;
    for (const HoleRow& h : result_->holes) {
      if (h.model != real.model || h.scene != real.scene || h.region != real.region) continue;
      ++compared;
      EXPECT_GE(h.share, 0.75 * real.lo) << h.scene << ", " << h.region;
      EXPECT_LE(h.share, 1.25 * real.hi) << h.scene << ", " << h.region;
      EXPECT_GT(h.pixels, 1000) << h.scene << ", " << h.region;
    }
  }
  EXPECT_EQ(compared, 4);
}

TEST_F(SensorCheckTest, TheEdgeAwayFromTheShadowIsMostlyClean) {
  ASSERT_FALSE(result_->shadow.empty());
  for (const ShadowRow& s : result_->shadow) {
    EXPECT_GE(s.clean_side_zero_share, 0.68 - 0.05) << s.box_m << " / " << s.wall_m;
    EXPECT_LE(s.clean_side_zero_share, 0.73 + 0.05) << s.box_m << " / " << s.wall_m;
  }
}

// The band lies away from the projector (left of the box) and measures 0.60–0.76 of the
// geometry b f (1/z_box − 1/z_wall), as in a real v1's raw frames, ragged along the edge: the
// matched share drawn per row spreads the width by 0.16 w / √12 ≈ 1.3 px for the 28 px band
// (the geometric band's spread is a pixel's rounding, 0 here). A mirrored projector or a flipped
// disparity shift puts no band there.
TEST_F(SensorCheckTest, ShadowBandLiesAwayFromTheProjectorAtItsRealShareOfTheGeometry) {
  ASSERT_EQ(result_->shadow.size(), 2u);
  for (const ShadowRow& s : result_->shadow) {
    EXPECT_TRUE(s.other_side_clear) << s.box_m;
    EXPECT_GE(s.width_px, 0.60 * s.predicted_px - 0.5) << s.box_m << " before " << s.wall_m;
    EXPECT_LE(s.width_px, 0.76 * s.predicted_px + 0.5) << s.box_m << " before " << s.wall_m;
  }
  EXPECT_GT(result_->shadow[0].width_sd_px, 0.6);
  EXPECT_NEAR(result_->shadow[0].predicted_px, 0.075 * 570.94 * (1.0 - 1.0 / 3.0), 0.05);
  EXPECT_FALSE(result_->box_reasons.empty());
}

// Every effect off: the frame's depth is the ideal render bit for bit and the colour untouched.
TEST(SensorFramePathTest, EverythingOffIsTheIdealRenderAndSeedsRepeat) {
  Scenario s = DefaultScenario();
  auto frame_of = [&](const render::DepthSensorConfig& sensor, render::SensorFrame* f,
                      render::TruthImages* images) {
    render::FrameSourceConfig fc;
    fc.world = s.world;
    fc.sensor = sensor;
    fc.visibility = false;
    render::FrameSource source(fc);
    sim::TruthFrame truth;
    source.Next(f, &truth, images, nullptr);
    source.Next(f, &truth, images, nullptr);  // frame 1
  };
  render::DepthSensorConfig ideal;
  ideal.model = render::DepthModel::kIdeal;
  render::SensorFrame a, b, c, d;
  render::TruthImages ia, ib, ic, id;
  frame_of(ideal, &a, &ia);
  frame_of(render::DepthSensorConfig::AllOff(render::DepthModel::kKinectV1), &b, &ib);
  EXPECT_EQ(cv::norm(b.depth_m, ib.ideal_depth_m, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.bgr, b.bgr, cv::NORM_INF), 0.0);
  frame_of(s.sensor, &c, &ic);
  frame_of(s.sensor, &d, &id);
  EXPECT_EQ(cv::norm(c.depth_m, d.depth_m, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(c.bgr, d.bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(c.invalid, d.invalid, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(c.depth_m, b.depth_m, cv::NORM_INF), 0.0);
  render::DepthSensorConfig other = s.sensor;
  other.seed ^= 1;
  frame_of(other, &d, &id);
  EXPECT_GT(cv::norm(c.depth_m, d.depth_m, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(c.bgr, d.bgr, cv::NORM_INF), 0.0);
}

// Dark hair at 1.8-3.1 m is kept, as in PCL's five_people frame, where every head's top is valid
// (at 1.68-1.76 m above the floor, dark hair included): in the scene made to resemble it
// (registered; hair colours drawn from the seed, mostly dark), each person's highest measured
// point lies within 4 cm of the top of their head. (With hair at its luminance, it was lost
// beyond 1.4 m and the tops came out 16 cm low.)
TEST(SensorFramePathTest, DarkHairIsKeptAtThreeMetresLikeTheRealFrame) {
  const Scenario s = LoadScenarioFile("configs/five_people.yaml");
  render::FrameSource source(s.SourceConfig());
  render::SensorFrame frame;
  sim::TruthFrame truth;
  render::TruthImages images;
  source.Next(&frame, &truth, &images, nullptr);
  const Eigen::Isometry3d X_WC = source.world().X_WC();
  std::vector<double> top(truth.agents.size(), -1.0);
  const render::Intrinsics& k = frame.intrinsics;
  for (int v = 0; v < frame.depth_m.rows; ++v)
    for (int u = 0; u < frame.depth_m.cols; ++u) {
      const int a = images.agent_index.at<int32_t>(v, u);
      const float z = frame.depth_m.at<float>(v, u), z0 = images.ideal_depth_m.at<float>(v, u);
      // The measured point on the agent's own surface (not the wall that registration or
      // lateral noise puts beside its edge).
      if (a < 0 || !(z > 0) || std::abs(z - z0) > 0.1) continue;
      top[a] = std::max(top[a], (X_WC * k.Unproject(u, v, z)).z());
    }
  ASSERT_EQ(truth.agents.size(), 5u);
  for (size_t a = 0; a < truth.agents.size(); ++a) {
    const double head_top = truth.agents[a].people[0].head_top_W.z();
    EXPECT_NEAR(top[a], head_top, 0.04) << "agent " << truth.agents[a].id;
    EXPECT_LT(truth.agents[a].visible_centroid_W.x(), 3.5);  // 1.8–3.1 m away
  }
}

// The default scenario reports a share for every reason, and a real scene has the geometric
// ones: shadows beside people, edges round them, the pillar's sides seen edge-on.
TEST(SensorFramePathTest, DefaultScenarioReportsEachReason) {
  RunOptions o;
  o.frames = 3;
  const RunResult r = RunScenario(DefaultScenario(), o);
  ASSERT_EQ(r.invalid_fraction.size(), 8u);  // every reason but valid
  EXPECT_GT(r.invalid_fraction.at("shadow"), 0.001);
  EXPECT_GT(r.invalid_fraction.at("edge"), 0.005);
  EXPECT_GT(r.invalid_fraction.at("grazing"), 1e-5);  // pillar sides
  EXPECT_GT(r.invalid_fraction.at("too_far"), 0.05);
  // Isolated holes at 0.2 % of the measurable pixels (hair more): between a tenth of a percent
  // of the image (the too-far share measures nothing) and a percent.
  EXPECT_GT(r.invalid_fraction.at("dropout"), 0.001);
  EXPECT_LT(r.invalid_fraction.at("dropout"), 0.01);
}

}  // namespace
}  // namespace crowdbench::apps

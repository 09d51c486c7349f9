// Renderer against geometry with known answers: metric depth, projection, visibility.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "common/error.h"
#include "render/egl_context.h"
#include "render/renderer.h"
#include "sim/world.h"

namespace crowdbench::render {
namespace {

// Tolerances: the bounds.
constexpr double kDepthTolerance_m = 0.002;
constexpr double kProjectionTolerance_px = 0.5;
constexpr double kVisibilityTolerance = 0.1;

class RendererTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { egl_ = std::make_unique<EglContext>(); }
  static void TearDownTestSuite() { egl_.reset(); }
  static std::unique_ptr<EglContext> egl_;

  static sim::WorldConfig OpenHall() {
    sim::WorldConfig c;
    c.hall.min_m = {-2, -10};
    c.hall.max_m = {20, 10};
    c.camera.height_m = 1.2;
    c.camera.pitch_deg = 0;
    c.camera.yaw_deg = 0;
    return c;
  }
};
std::unique_ptr<EglContext> RendererTest::egl_;

void RenderColorDepth(const sim::WorldConfig& c, cv::Mat* bgr, cv::Mat* depth) {
  sim::World world(c);
  Renderer renderer(world);
  renderer.UpdateScene(world);
  renderer.RenderColorDepth(bgr, depth);
}

TEST_F(RendererTest, BoxFaceDepthIsMetricPlanarZ) {
  for (double d : {0.5, 1.0, 2.0, 3.0, 4.5, 6.0}) {
    sim::WorldConfig c = OpenHall();
    // An 8 m × 8 m plate whose front face is at x = d, straight ahead of the camera.
    char box[256];
    std::snprintf(box, sizeof box,
                  "<geom type=\"box\" pos=\"%g 0 1.2\" size=\"0.05 4 4\" rgba=\"1 1 1 1\" "
                  "contype=\"0\" conaffinity=\"0\"/>\n",
                  d + 0.05);
    c.extra_worldbody = box;
    cv::Mat bgr, depth;
    RenderColorDepth(c, &bgr, &depth);
    ASSERT_EQ(depth.rows, 480);
    ASSERT_EQ(depth.cols, 640);
    // Planar depth is the same over the whole face, not only at the centre.
    for (auto [u, v] : {std::pair{320, 240}, {100, 240}, {540, 60}, {320, 300}}) {
      EXPECT_NEAR(depth.at<float>(v, u), d, kDepthTolerance_m) << "d=" << d << " u=" << u
                                                               << " v=" << v;
    }
  }
}

TEST_F(RendererTest, KnownPointProjectsToExpectedPixel) {
  // The last two put the sensor on a turned robot, off its centre: the image must follow the
  // robot's pose composed with the extrinsic.
  struct Case {
    double yaw_deg, pitch_deg;
    Eigen::Vector3d p_W;
    double robot_heading_deg = 0, forward_m = 0, left_m = 0;
    Eigen::Vector2d robot_m{0, 0};
  };
  for (const Case& k : {Case{0, 0, {3.0, 0.4, 1.5}}, Case{0, -15, {2.5, -0.6, 0.6}},
                        Case{20, -10, {3.0, 1.5, 1.0}}, Case{-30, 5, {2.0, -1.5, 1.6}},
                        Case{-20, -5, {3.5, 1.0, 1.2}, 35, 0.15, -0.1, {1.0, -0.5}},
                        Case{10, 0, {-1.0, -6.0, 1.4}, -100, 0.2, 0.05, {0.5, 0.5}}}) {
    sim::WorldConfig c = OpenHall();
    c.camera.yaw_deg = k.yaw_deg;
    c.camera.pitch_deg = k.pitch_deg;
    c.camera.forward_m = k.forward_m;
    c.camera.left_m = k.left_m;
    c.robot.position_m = k.robot_m;
    c.robot.heading_deg = k.robot_heading_deg;
    c.quality.numslices = 48;
    c.quality.numstacks = 32;
    char sphere[256];
    std::snprintf(sphere, sizeof sphere,
                  "<geom type=\"sphere\" pos=\"%g %g %g\" size=\"0.03\" rgba=\"1 0 0 1\" "
                  "contype=\"0\" conaffinity=\"0\"/>\n",
                  k.p_W.x(), k.p_W.y(), k.p_W.z());
    c.extra_worldbody = sphere;
    cv::Mat bgr, depth;
    RenderColorDepth(c, &bgr, &depth);
    // The optical frame from its definition: right, down, forward of a camera that looks
    // along heading + yaw, pitched by pitch_deg, at the robot's pose plus the rotated offset.
    const double psi = (k.robot_heading_deg + k.yaw_deg) * M_PI / 180, th = k.pitch_deg * M_PI / 180;
    const double h = k.robot_heading_deg * M_PI / 180;
    const Eigen::Vector3d eye(k.robot_m.x() + std::cos(h) * k.forward_m - std::sin(h) * k.left_m,
                              k.robot_m.y() + std::sin(h) * k.forward_m + std::cos(h) * k.left_m,
                              c.camera.height_m);
    const Eigen::Vector3d fwd(std::cos(th) * std::cos(psi), std::cos(th) * std::sin(psi), std::sin(th));
    const Eigen::Vector3d right(std::sin(psi), -std::cos(psi), 0);
    const Eigen::Vector3d down = fwd.cross(right);
    const Eigen::Vector3d d = k.p_W - eye;
    const Eigen::Vector3d p_C(d.dot(right), d.dot(down), d.dot(fwd));
    const Eigen::Vector2d expected =
        Intrinsics::FromFovy(c.camera.fovy_deg, 640, 480).Project(p_C);
    // Centroid of the sphere's pixels: the only red ones (the hall is grey).
    double su = 0, sv = 0, n = 0;
    for (int v = 0; v < bgr.rows; ++v)
      for (int u = 0; u < bgr.cols; ++u) {
        const cv::Vec3b c = bgr.at<cv::Vec3b>(v, u);
        if (c[2] > 60 && c[1] < c[2] / 3 && c[0] < c[2] / 3) su += u, sv += v, n += 1;
      }
    ASSERT_GT(n, 20) << "sphere not in view";
    EXPECT_NEAR(su / n, expected.x(), kProjectionTolerance_px);
    EXPECT_NEAR(sv / n, expected.y(), kProjectionTolerance_px);
  }
}

TEST_F(RendererTest, IntrinsicsFollowFovy) {
  const Intrinsics k = Intrinsics::FromFovy(45.6, 640, 480);
  EXPECT_NEAR(k.fy, 570.9, 0.5);  // Kinect v1's focal length
  EXPECT_DOUBLE_EQ(k.fx, k.fy);
  EXPECT_DOUBLE_EQ(k.cx, 319.5);
  EXPECT_DOUBLE_EQ(k.cy, 239.5);
}

crowds::AgentSpec Standing(int id, double x, double y) {
  crowds::AgentSpec a;
  a.id = id;
  a.path_m = {{x, y}};
  a.height_m = 1.75;
  return a;
}

// Ground truth of the first frame of a world, visibility included.
sim::TruthFrame TruthOf(const sim::WorldConfig& c) {
  sim::World world(c);
  Renderer renderer(world);
  renderer.UpdateScene(world);
  cv::Mat bgr, depth, index;
  renderer.RenderColorDepth(&bgr, &depth);
  renderer.RenderSegmentation(world, &index);
  sim::TruthFrame truth = world.Truth(0);
  renderer.AnnotateVisibility(world, index, depth, &truth);
  return truth;
}

// Pixels of each agent rendered in a world of its own: the independent geometric reference.
cv::Mat AloneMask(const sim::WorldConfig& base, const crowds::AgentSpec& agent) {
  sim::WorldConfig c = base;
  c.agents = {agent};
  sim::World world(c);
  Renderer renderer(world);
  renderer.UpdateScene(world);
  cv::Mat index;
  renderer.RenderSegmentation(world, &index);
  return index == 0;
}

// A plate whose edge lies in the vertical plane through the camera and a standing agent's axis
// hides exactly the agent's left half: the body is mirror-symmetric, so the answer is 1/2.
TEST_F(RendererTest, AgentHalfBehindAnEdgeHasHalfVisibility) {
  sim::WorldConfig c = OpenHall();
  c.agents = {Standing(1, 5.0, 0.0)};
  c.extra_worldbody =
      "<geom type=\"box\" pos=\"2.5 1.5 1.5\" size=\"0.01 1.5 1.5\" contype=\"0\" "
      "conaffinity=\"0\"/>\n";
  const sim::TruthFrame truth = TruthOf(c);
  EXPECT_NEAR(truth.agents[0].visibility, 0.5, kVisibilityTolerance);
  EXPECT_NEAR(truth.agents[0].visibility, 0.5, 0.02);  // what it actually achieves
  EXPECT_FALSE(truth.agents[0].truncated);
}

// Two agents, the nearer one hiding part of the farther one. The reference is built
// independently: each agent rendered in a world of its own, B's pixels not covered by A's.
TEST_F(RendererTest, AgentPartlyHiddenByAnotherMatchesGeometry) {
  sim::WorldConfig c = OpenHall();
  const double half_width = 0.225 + 0.05;  // shoulder joint offset + arm radius (1.75 m body)
  const crowds::AgentSpec a = Standing(1, 3.0, 0.0);
  const crowds::AgentSpec b = Standing(2, 6.0, -2.0 * half_width);
  c.agents = {a, b};
  const sim::TruthFrame truth = TruthOf(c);

  const cv::Mat mask_a = AloneMask(c, a), mask_b = AloneMask(c, b);
  const double b_total = cv::countNonZero(mask_b);
  const double reference_b = cv::countNonZero(mask_b & ~mask_a) / b_total;
  ASSERT_GT(b_total, 1000);
  EXPECT_GT(reference_b, 0.3);
  EXPECT_LT(reference_b, 0.8);
  EXPECT_NEAR(truth.agents[1].visibility, reference_b, kVisibilityTolerance);
  EXPECT_NEAR(truth.agents[1].visibility, reference_b, 0.01);  // what it actually achieves
  EXPECT_NEAR(truth.agents[0].visibility, 1.0, 1e-9);
  EXPECT_EQ(truth.agents[1].unoccluded_px, static_cast<int>(b_total));
  EXPECT_EQ(truth.agents[0].visible_px, cv::countNonZero(mask_a));
}

TEST_F(RendererTest, AgentBehindPillarIsInViewButNotVisible) {
  sim::WorldConfig c = OpenHall();
  c.hall.pillars = {{{2.5, 0.0}, 0.35}};
  c.agents = {Standing(1, 4.5, 0.0), Standing(2, 3.0, 1.2)};
  const sim::TruthFrame truth = TruthOf(c);
  EXPECT_EQ(truth.agents[0].visible_px, 0);
  EXPECT_GT(truth.agents[0].unoccluded_px, 1000);
  EXPECT_EQ(truth.agents[0].visibility, 0.0);
  EXPECT_TRUE(truth.agents[0].box.empty());
  EXPECT_NEAR(truth.agents[1].visibility, 1.0, 1e-9);
}

// An agent whose axis lies on the ray through the left image border is half in the picture:
// visibility counts the whole silhouette, so about half of the agent is seen.
TEST_F(RendererTest, AgentHalfOutOfTheImageHasHalfVisibility) {
  sim::WorldConfig c = OpenHall();
  const Intrinsics k = Intrinsics::FromFovy(c.camera.fovy_deg, 640, 480);
  const double depth = 4.0;
  const double left_edge_y = (k.cx + 0.5) / k.fx * depth;  // world +y is image left
  c.agents = {Standing(1, depth, left_edge_y)};
  const sim::TruthFrame truth = TruthOf(c);
  const sim::AgentTruth& a = truth.agents[0];
  EXPECT_TRUE(a.truncated);
  EXPECT_NEAR(a.visibility, 0.5, kVisibilityTolerance);
  EXPECT_NEAR(static_cast<double>(a.unoccluded_px) / a.silhouette_px, 0.5, kVisibilityTolerance);
  EXPECT_EQ(a.unoccluded_px, a.visible_px);  // nothing in front of it
  EXPECT_EQ(a.box.x0, 0);
}

// An agent outside the hall, behind a wall, is not visible (the walls stay in the id pass).
TEST_F(RendererTest, AgentBehindTheHallWallIsHidden) {
  sim::WorldConfig c = OpenHall();
  c.hall.max_m = {4.0, 10.0};
  c.agents = {Standing(1, 5.0, 0.0), Standing(2, 3.0, 1.0)};
  const sim::TruthFrame truth = TruthOf(c);
  EXPECT_EQ(truth.agents[0].visible_px, 0);
  EXPECT_GT(truth.agents[0].silhouette_px, 1000);
  EXPECT_NEAR(truth.agents[1].visibility, 1.0, 1e-9);
}

TEST_F(RendererTest, DepthAndSegmentationAgree) {
  sim::WorldConfig c = OpenHall();
  c.agents = {Standing(1, 3.0, 0.3)};
  sim::World world(c);
  Renderer renderer(world);
  renderer.UpdateScene(world);
  cv::Mat bgr, depth, index;
  renderer.RenderColorDepth(&bgr, &depth);
  renderer.RenderSegmentation(world, &index);
  // Agent pixels lie within the body's depth span (3 m ± 0.3 m), and only those.
  int agent_px = 0, wrong = 0;
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u)
      if (index.at<int32_t>(v, u) == 0) {
        ++agent_px;
        const float z = depth.at<float>(v, u);
        if (z < 2.6f || z > 3.4f) ++wrong;
      }
  EXPECT_GT(agent_px, 5000);
  EXPECT_EQ(wrong, 0);
}

}  // namespace
}  // namespace crowdbench::render

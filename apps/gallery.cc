#include "apps/gallery.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/files.h"
#include "common/interrupt.h"
#include "apps/pictures.h"
#include "crowds/body.h"
#include "crowds/kinds.h"
#include "render/egl_context.h"
#include "render/renderer.h"

namespace crowdbench::apps {
namespace {

namespace fs = std::filesystem;
using crowds::AgentKind;

// Seen from 3 m, turned 48° from facing the sensor: front and left side both show.
constexpr double kDistance_m = 3.0;
constexpr double kHeading_rad = M_PI - 0.84;

crowds::Appearance Look(const Eigen::Vector3f& shirt, const Eigen::Vector3f& trousers,
                        const Eigen::Vector3f& skin, const Eigen::Vector3f& hair, int pattern) {
  crowds::Appearance a;
  a.shirt_rgb = shirt;
  a.trousers_rgb = trousers;
  a.skin_rgb = skin;
  a.hair_rgb = hair;
  a.pattern = pattern;
  return a;
}

}  // namespace

sim::WorldConfig GalleryWorld(AgentKind kind, double* advance_s) {
  sim::WorldConfig c;
  c.hall.min_m = {-2, -8};
  c.hall.max_m = {14, 8};
  c.hall.wall_height_m = 6.0;  // fills the view above the agent
  c.camera.height_m = 1.2;
  c.camera.yaw_deg = 0;
  c.camera.pitch_deg = -6;
  crowds::AgentSpec a;
  a.id = 1;
  a.kind = kind;
  const crowds::KindProfile& profile = crowds::Profile(kind);
  a.height_m = kind == AgentKind::kChild ? 1.25 : 1.75;
  a.second_height_m = 1.68;
  static const Eigen::Vector3f kSkin[] = {
      {0.89f, 0.69f, 0.55f}, {0.63f, 0.44f, 0.31f}, {0.96f, 0.80f, 0.69f}, {0.45f, 0.30f, 0.21f}};
  const int k = static_cast<int>(kind);
  const Eigen::Vector3f shirts[] = {{0.15f, 0.35f, 0.75f}, {0.85f, 0.55f, 0.1f},
                                    {0.2f, 0.55f, 0.3f},   {0.7f, 0.15f, 0.15f},
                                    {0.45f, 0.25f, 0.6f},  {0.1f, 0.55f, 0.6f},
                                    {0.75f, 0.7f, 0.55f}};
  a.appearance = Look(shirts[k], {0.15f, 0.16f, 0.22f}, kSkin[k % 4], {0.06f, 0.04f, 0.03f},
                      k % 3);
  a.second_appearance = Look({0.8f, 0.45f, 0.5f}, {0.3f, 0.28f, 0.25f}, kSkin[(k + 2) % 4],
                             {0.55f, 0.53f, 0.5f}, 0);
  // Mid-stride: a quarter gait cycle walked when the agent reaches the target point.
  const Eigen::Vector2d target(kDistance_m, 0.0);
  const Eigen::Vector2d dir(std::cos(kHeading_rad), std::sin(kHeading_rad));
  const double walked = 1.25 * crowds::GaitCycleLength(a);
  a.speed_mps = profile.walks ? profile.speed_mean_mps : 0.0;
  a.path_m = {target - walked * dir, target + 3.0 * dir};
  if (!profile.walks) a.path_m = {target, target + dir};  // stands, facing along dir
  a.end = crowds::PathEnd::kStop;
  c.agents = {a};
  *advance_s = profile.walks ? walked / a.speed_mps : 0.1;
  return c;
}

sim::WorldConfig PoseGalleryWorld(crowds::Pose pose, double* advance_s) {
  sim::WorldConfig c = GalleryWorld(AgentKind::kPerson, advance_s);
  crowds::AgentSpec& a = c.agents[0];
  a.pose = pose;
  const Eigen::Vector2d target(kDistance_m, 0.0);
  const Eigen::Vector2d dir(std::cos(kHeading_rad), std::sin(kHeading_rad));
  if (pose == crowds::Pose::kRunning) {
    a.speed_mps = 3.0;
    const double walked = 1.25 * crowds::GaitCycleLength(a);
    a.path_m = {target - walked * dir, target + 3.0 * dir};
    *advance_s = walked / a.speed_mps;
  }
  const bool still = crowds::PoseStaysPut(pose) || pose == crowds::Pose::kTalking ||
                     pose == crowds::Pose::kWaving || pose == crowds::Pose::kTouching;
  if (still) {
    a.path_m = {target};
    a.speed_mps = 0.0;
    a.facing_deg = kHeading_rad * 180.0 / M_PI;
    *advance_s = 0.3;
  }
  if (pose == crowds::Pose::kSitting) {
    // A 0.45 m stool, 0.5 m square, under the hips.
    const Eigen::Vector2d seat = crowds::SeatPoint_W(a);
    scenes::Obstacle bench;
    bench.min_m = seat - Eigen::Vector2d(0.25, 0.25);
    bench.max_m = seat + Eigen::Vector2d(0.25, 0.25);
    bench.height_m = 0.45;
    c.hall.obstacles.push_back(bench);
    a.seat_height_m = bench.height_m;
  }
  return c;
}

namespace {

constexpr int kTileW = 300, kTileH = 400, kLabelH = 26;

/// The agent (index 0) of `config` rendered after `advance_s`, cropped with a margin and scaled
/// to a fixed-size tile.
cv::Mat RenderTile(const sim::WorldConfig& config, double advance_s, const std::string& name) {
  sim::World world(config);
  world.Advance(advance_s);
  render::Renderer renderer(world);
  renderer.UpdateScene(world);
  cv::Mat bgr, depth, index;
  renderer.RenderColorDepth(&bgr, &depth);
  renderer.RenderSegmentation(world, &index);
  const cv::Rect box = cv::boundingRect(index == 0);
  CB_CHECK(box.area() > 0, "gallery: the " << name << " is not in view");
  const int margin = 14;
  cv::Rect want(box.x - margin, box.y - margin, box.width + 2 * margin, box.height + 2 * margin);
  const double scale = std::min({1.0, static_cast<double>(kTileW) / want.width,
                                 static_cast<double>(kTileH) / want.height});
  const int w = std::min(bgr.cols, static_cast<int>(std::lround(kTileW / scale)));
  const int h = std::min(bgr.rows, static_cast<int>(std::lround(kTileH / scale)));
  const cv::Rect crop(std::clamp(box.x + box.width / 2 - w / 2, 0, bgr.cols - w),
                      std::clamp(box.y + box.height / 2 - h / 2, 0, bgr.rows - h), w, h);
  cv::Mat tile;
  cv::resize(bgr(crop), tile, {kTileW, kTileH}, 0, 0, cv::INTER_AREA);
  return tile;
}

cv::Mat Labelled(const cv::Mat& tile, const std::string& name) {
  cv::Mat labelled(kTileH + kLabelH, kTileW, CV_8UC3, cv::Scalar(255, 255, 255));
  tile.copyTo(labelled(cv::Rect(0, kLabelH, kTileW, kTileH)));
  cv::putText(labelled, name, {8, 19}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(40, 40, 40), 1,
              cv::LINE_AA);
  return labelled;
}

/// Contact sheet of labelled tiles, 4 (kinds) or 6 (poses) to a row, at 3/4 size.
void WriteSheet(const fs::path& file, const std::vector<cv::Mat>& tiles, int cols) {
  const int rows = (static_cast<int>(tiles.size()) + cols - 1) / cols;
  const int cell_h = kTileH + kLabelH;
  cv::Mat sheet(rows * cell_h, cols * kTileW, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < tiles.size(); ++i)
    tiles[i].copyTo(sheet(cv::Rect(static_cast<int>(i % cols) * kTileW,
                                   static_cast<int>(i / cols) * cell_h, kTileW, cell_h)));
  cv::Mat small;
  cv::resize(sheet, small, {}, 0.75, 0.75, cv::INTER_AREA);
  WritePng(file, small, 9);
}

/// Renders every kind and every pose and writes their pictures into `dir`; stops between tiles
/// on SIGINT / SIGTERM.
void RenderGallery(const fs::path& dir) {
  render::EglContext egl;
  std::vector<cv::Mat> kinds, poses;
  for (int k = 0; k < crowds::kAgentKindCount; ++k) {
    ThrowIfInterrupted();
    const AgentKind kind = static_cast<AgentKind>(k);
    const std::string name(crowds::KindName(kind));
    double advance_s = 0;
    const sim::WorldConfig world = GalleryWorld(kind, &advance_s);
    const cv::Mat tile = RenderTile(world, advance_s, name);
    WritePng(dir / ("kind_" + name + ".png"), tile, 9);
    kinds.push_back(Labelled(tile, name));
  }
  WriteSheet(dir / "kinds.png", kinds, 4);
  for (const auto& [name, pose] : crowds::kPoseNames) {
    ThrowIfInterrupted();
    double advance_s = 0;
    const sim::WorldConfig world = PoseGalleryWorld(pose, &advance_s);
    const cv::Mat tile = RenderTile(world, advance_s, std::string(name));
    WritePng(dir / ("pose_" + std::string(name) + ".png"), tile, 9);
    poses.push_back(Labelled(tile, std::string(name)));
  }
  WriteSheet(dir / "poses.png", poses, 6);
}

}  // namespace

void WriteKindGallery(const fs::path& out_dir, bool force) {
  WriteStaged(out_dir, force, "gallery", [](const fs::path& dir) {
    RenderGallery(dir);
    ThrowIfInterrupted();
  });
}

}  // namespace crowdbench::apps

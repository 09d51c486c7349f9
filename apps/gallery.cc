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

namespace {

/// Renders every kind and writes its pictures into `dir`; stops between kinds on SIGINT / SIGTERM.
void RenderKindGallery(const fs::path& dir) {
  render::EglContext egl;
  constexpr int kTileW = 300, kTileH = 400, kLabelH = 26;
  std::vector<cv::Mat> tiles;
  for (int k = 0; k < crowds::kAgentKindCount; ++k) {
    ThrowIfInterrupted();
    const AgentKind kind = static_cast<AgentKind>(k);
    double advance_s = 0;
    sim::World world(GalleryWorld(kind, &advance_s));
    world.Advance(advance_s);
    render::Renderer renderer(world);
    renderer.UpdateScene(world);
    cv::Mat bgr, depth, index;
    renderer.RenderColorDepth(&bgr, &depth);
    renderer.RenderSegmentation(world, &index);
    const cv::Rect box = cv::boundingRect(index == 0);
    CB_CHECK(box.area() > 0, "gallery: the " << crowds::KindName(kind) << " is not in view");
    // The agent with a margin, scaled to fit a fixed-size tile (cut from the frame around it).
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
    const std::string name(crowds::KindName(kind));
    WritePng(dir / ("kind_" + name + ".png"), tile, 9);
    cv::Mat labelled(kTileH + kLabelH, kTileW, CV_8UC3, cv::Scalar(255, 255, 255));
    tile.copyTo(labelled(cv::Rect(0, kLabelH, kTileW, kTileH)));
    cv::putText(labelled, name, {8, 19}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(40, 40, 40),
                1, cv::LINE_AA);
    tiles.push_back(labelled);
  }
  // Contact sheet: 4 × 2 tiles, the last one blank.
  constexpr int kCols = 4;
  const int rows = (static_cast<int>(tiles.size()) + kCols - 1) / kCols;
  const int cell_h = kTileH + kLabelH;
  cv::Mat sheet(rows * cell_h, kCols * kTileW, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < tiles.size(); ++i)
    tiles[i].copyTo(sheet(cv::Rect(static_cast<int>(i % kCols) * kTileW,
                                   static_cast<int>(i / kCols) * cell_h, kTileW, cell_h)));
  cv::Mat small;
  cv::resize(sheet, small, {}, 0.75, 0.75, cv::INTER_AREA);
  WritePng(dir / "kinds.png", small, 9);
}

}  // namespace

void WriteKindGallery(const fs::path& out_dir, bool force) {
  WriteStaged(out_dir, force, "gallery", [](const fs::path& dir) {
    RenderKindGallery(dir);
    ThrowIfInterrupted();
  });
}

}  // namespace crowdbench::apps

#pragma once
// MuJoCo offscreen rendering of the sensor camera: colour, metric depth and segmentation.
//
// Inputs: the model (fixed), mjData after kinematics (per frame). Outputs: images in OpenCV's
// layout (row 0 at the top): BGR8, planar depth in metres (float), per-pixel agent index (int32,
// -1 = static scene or background). Needs a current OpenGL context (EglContext).
//
// Depth: MuJoCo's buffer value d maps to planar z by z = n / (1 − d (1 − n/f)) with
// n = znear·extent, f = zfar·extent (the model pins stat.extent so this never changes).

#include <mujoco/mujoco.h>

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "render/intrinsics.h"
#include "sim/ground_truth.h"
#include "sim/world.h"

namespace crowdbench::render {

/// Time of each pass of the last frame (ms).
struct RenderTimings {
  double scene_ms = 0;         ///< mjv_updateScene
  double rgb_ms = 0;           ///< colour pass: draw + read colour and depth (one readback)
  double depth_ms = 0;         ///< depth linearisation + flip
  double segmentation_ms = 0;  ///< segmentation pass: draw + read + decode
  double projector_ms = 0;     ///< depth pass from the IR projector (v1 projector shadow)
  double visibility_ms = 0;    ///< unoccluded-silhouette passes for the ground truth
  int visibility_passes = 0;
};

/// A camera beside the main one: offset_x_m along the main camera's x axis, the same
/// orientation, focal_scale × its focal length, an image of width_px × height_px (0: the main
/// camera's; at most it) with the principal point at its centre (a depth sensor's IR camera and
/// projector beside its colour camera, or the projector beside the IR camera).
struct SideView {
  double offset_x_m = 0.0;
  double focal_scale = 1.0;
  int width_px = 0, height_px = 0;
};

class Renderer {
 public:
  /// @pre an OpenGL context is current. @throws Error if the offscreen buffer is unavailable.
  explicit Renderer(const sim::World& world);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const Intrinsics& intrinsics() const { return intrinsics_; }
  double near_m() const { return near_m_; }
  double far_m() const { return far_m_; }

  /// Builds the abstract scene from the world's current state. Call once per frame first.
  void UpdateScene(sim::World& world);
  /// One draw gives colour and depth. Where nothing was hit, depth is 0.
  void RenderColorDepth(cv::Mat* bgr, cv::Mat* depth_m);
  /// Flat-shaded id render; each pixel gets the index of the agent it shows, -2 for a static geom
  /// that can hide agents (see World::GeomCanHideAgents), or -1.
  /// With `ir_reflectance` (CV_32F), also the IR reflectance of what each pixel shows
  /// (World::GeomIrReflectance; the floor and walls, left out of this pass, read 0.5); with
  /// `ir_hair` (CV_8U), 1 where the pixel shows hair (World::GeomIsHair), else 0.
  /// `view`: seen from a camera beside the main one (SideView).
  void RenderSegmentation(const sim::World& world, cv::Mat* agent_index,
                          cv::Mat* ir_reflectance = nullptr, cv::Mat* ir_hair = nullptr,
                          const SideView& view = {});
  /// Planar depth seen from a camera beside the main one (a structured-light sensor's IR
  /// projector, or its IR camera beside the colour camera), flat-shaded. Planar depth is the same
  /// in both frames for the same point, so the images compare directly.
  void RenderShiftedDepth(const sim::World& world, const SideView& view, cv::Mat* depth_m);
  /// Fills visible_px and box from `agent_index`; with `silhouettes` also unoccluded_px,
  /// silhouette_px, visibility and truncated (else visibility = -1). Silhouettes come from id
  /// renders of the agents alone through windows that may reach past the image border, several
  /// agents per pass when their windows do not overlap. See docs/ground_truth.md.
  /// `depth_m`: the ideal depth of the same frame (it spares passes for agents that nothing can
  /// hide).
  void AnnotateVisibility(const sim::World& world, const cv::Mat& agent_index,
                          const cv::Mat& depth_m, sim::TruthFrame* truth, bool silhouettes = true);

  const RenderTimings& timings() const { return timings_; }

 private:
  void ReadSegmentation(const mjrRect& rect, const std::vector<int>& segid_agent, cv::Mat* agent_index,
                        const std::vector<float>* segid_reflectance, cv::Mat* ir_reflectance,
                        const std::vector<uint8_t>* segid_hair, cv::Mat* ir_hair);
  /// Keeps in scene_ the geoms of `geoms` that can touch a pixel of a camera whose eye is
  /// offset_x_m along the camera's x axis.
  void CullToFrustum(const sim::World& world, const std::vector<mjvGeom>& geoms, double offset_x_m);
  void LineariseDepth(cv::Mat* depth_m) const { LineariseDepth(viewport_, depth_m); }
  void LineariseDepth(const mjrRect& rect, cv::Mat* depth_m) const;
  /// Whether `view`'s field of view lies within the main camera's in both directions.
  bool Narrower(const SideView& view) const;
  /// The image rectangle of `view` (the main viewport's corner).
  mjrRect ViewRect(const SideView& view) const;
  /// Moves scene_'s cameras to `view` (from `eye`, the main camera's).
  void PlaceSideView(const mjvGLCamera eye[2], const SideView& view);
  std::vector<int> SegidToAgent(const sim::World& world) const;
  // AnnotateVisibility's steps (renderer.cc).
  struct AgentWindow;
  struct SilhouettePass;
  std::vector<AgentWindow> SilhouetteWindows(const sim::World& world, int n_agents) const;
  void BoundSilhouette(const sim::World& world, const Eigen::Isometry3d& X_CW,
                       AgentWindow* agent) const;
  void MarkAgentsNeedingPasses(const cv::Mat& agent_index, const cv::Mat& depth_m,
                               const std::vector<int>& visible_px,
                               std::vector<AgentWindow>* agents) const;
  std::vector<SilhouettePass> PackSilhouettePasses(const std::vector<AgentWindow>& agents) const;
  void RenderSilhouettePasses(const sim::World& world, const std::vector<SilhouettePass>& passes,
                              std::vector<AgentWindow>* agents);
  mjrRect DrawSilhouettePass(const SilhouettePass& pass, const mjvGLCamera full[2],
                             const std::vector<AgentWindow>& agents);
  void CountSilhouettePixels(const SilhouettePass& pass, const mjrRect& rect,
                             const std::vector<int>& segid_agent, std::vector<AgentWindow>* agents);

  mjvScene scene_;
  mjrContext context_;
  mjvCamera camera_;
  mjvOption option_;
  mjrRect viewport_;
  Intrinsics intrinsics_;
  double near_m_ = 0, far_m_ = 0;
  std::vector<unsigned char> rgb_buffer_;
  std::vector<float> depth_buffer_;
  std::vector<mjvGeom> saved_geoms_;
  std::vector<mjvGeom> all_geoms_;  // the scene before frustum culling
  int segid_count_ = 0;  // scene size before culling: segids run up to it
  RenderTimings timings_;
};

}  // namespace crowdbench::render

#include "render/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "common/parallel.h"
#include "common/stopwatch.h"

namespace crowdbench::render {
namespace {

constexpr int kMaxGeoms = 20000;
constexpr int kSceneOccluder = -2;  // id-pass pixel of a static geom that can hide agents
constexpr float kBackgroundIrReflectance = 0.5f;  // floor and walls (not drawn in the id pass)

struct PixelBox {
  int x0, y0, x1, y1;  // inclusive
  bool Overlaps(const PixelBox& o) const {
    return !(x1 < o.x0 || o.x1 < x0 || y1 < o.y0 || o.y1 < y0);
  }
};

// Agent index of an id-pass pixel (r + 256 g + 65536 b = segid + 1), kSceneOccluder, or -1.
inline int AgentAt(const unsigned char* px, const std::vector<int>& segid_agent) {
  const int id = px[0] + 256 * px[1] + 65536 * px[2] - 1;
  return id >= 0 && id < static_cast<int>(segid_agent.size()) ? segid_agent[id] : -1;
}

}  // namespace

Renderer::Renderer(const sim::World& world) {
  const mjModel* m = world.model();
  const sim::CameraMount& cam = world.camera();
  mjv_defaultScene(&scene_);
  mjr_defaultContext(&context_);
  mjv_defaultCamera(&camera_);
  mjv_defaultOption(&option_);
  mjv_makeScene(m, &scene_, kMaxGeoms);
  mjr_makeContext(m, &context_, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  CB_CHECK(context_.currentBuffer == mjFB_OFFSCREEN,
           "MuJoCo offscreen framebuffer unavailable (EGL context without FBO support?)");
  CB_CHECK(context_.offWidth >= cam.width_px && context_.offHeight >= cam.height_px,
           "offscreen buffer " << context_.offWidth << "x" << context_.offHeight
                               << " is smaller than the sensor image");
  camera_.type = mjCAMERA_FIXED;
  camera_.fixedcamid = world.camera_id();
  viewport_ = {0, 0, cam.width_px, cam.height_px};
  intrinsics_ = Intrinsics::FromFovy(cam.fovy_deg, cam.width_px, cam.height_px);
  near_m_ = m->vis.map.znear * m->stat.extent;
  far_m_ = m->vis.map.zfar * m->stat.extent;
  scene_.flags[mjRND_SKYBOX] = 0;
  scene_.flags[mjRND_SHADOW] = m->vis.quality.shadowsize > 0;
  rgb_buffer_.resize(3 * cam.width_px * cam.height_px);
  depth_buffer_.resize(cam.width_px * cam.height_px);
}

Renderer::~Renderer() {
  mjr_freeContext(&context_);
  mjv_freeScene(&scene_);
}

void Renderer::UpdateScene(sim::World& world) {
  Stopwatch sw;
  mjv_updateScene(world.model(), world.data(), &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
  segid_count_ = scene_.ngeom;
  all_geoms_.assign(scene_.geoms, scene_.geoms + scene_.ngeom);  // silhouettes need them all
  CullToFrustum(world, all_geoms_, 0.0);
  timings_.scene_ms = sw.ElapsedMs();
}

void Renderer::CullToFrustum(const sim::World& world, const std::vector<mjvGeom>& geoms,
                             double offset_x_m) {
  // Frustum culling: MuJoCo draws every geom, and each draw costs on a CPU rasteriser. A geom
  // whose bounding sphere lies wholly outside one side of the view frustum cannot touch a pixel,
  // so dropping it changes no image. (Planes have no bounding radius and always stay.)
  const mjModel* m = world.model();
  const Eigen::Isometry3d X_CW = world.X_WC().inverse();
  const double ax = std::atan((0.5 * viewport_.width + 1) / intrinsics_.fx);
  const double ay = std::atan((0.5 * viewport_.height + 1) / intrinsics_.fy);
  const double cx = std::cos(ax), sx = std::sin(ax), cy = std::cos(ay), sy = std::sin(ay);
  int k = 0;
  for (const mjvGeom& g : geoms) {
    bool keep = true;
    if (g.objtype == mjOBJ_GEOM && g.objid >= 0 && m->geom_rbound[g.objid] > 0) {
      const double r = m->geom_rbound[g.objid];
      Eigen::Vector3d p = X_CW * Eigen::Vector3d(g.pos[0], g.pos[1], g.pos[2]);
      p.x() -= offset_x_m;
      keep = p.z() > near_m_ - r && -p.x() * cx + p.z() * sx > -r && p.x() * cx + p.z() * sx > -r &&
             -p.y() * cy + p.z() * sy > -r && p.y() * cy + p.z() * sy > -r;
    }
    if (keep) scene_.geoms[k++] = g;
  }
  scene_.ngeom = k;
}

bool Renderer::Narrower(const SideView& view) const {
  const double w = view.width_px > 0 ? view.width_px : viewport_.width;
  const double h = view.height_px > 0 ? view.height_px : viewport_.height;
  return w / view.focal_scale <= viewport_.width && h / view.focal_scale <= viewport_.height;
}

mjrRect Renderer::ViewRect(const SideView& view) const {
  const int w = view.width_px > 0 ? view.width_px : viewport_.width;
  const int h = view.height_px > 0 ? view.height_px : viewport_.height;
  CB_CHECK(w <= viewport_.width && h <= viewport_.height,
           "Renderer: a side view of " << w << " x " << h << " px exceeds the main image");
  return {0, 0, w, h};
}

void Renderer::LineariseDepth(const mjrRect& rect, cv::Mat* depth_m) const {
  const int w = rect.width, h = rect.height;
  depth_m->create(h, w, CV_32F);
  const float n = static_cast<float>(near_m_), f = static_cast<float>(far_m_);
  const float k = 1.0f - n / f;
  ParallelRows(h, [&](int row_begin, int row_end) {
    for (int r = row_begin; r < row_end; ++r) {
      const float* src = depth_buffer_.data() + static_cast<size_t>(h - 1 - r) * w;
      float* dst = depth_m->ptr<float>(r);
      // The cleared buffer (1.0) means nothing was hit: 0, as for any invalid depth.
      for (int c = 0; c < w; ++c) dst[c] = src[c] < 1.0f ? n / (1.0f - src[c] * k) : 0.0f;
    }
  });
}

void Renderer::PlaceSideView(const mjvGLCamera eye[2], const SideView& view) {
  for (int e = 0; e < 2; ++e) {
    mjvGLCamera& cam = scene_.camera[e];
    // right = forward × up (MuJoCo's camera looks along −z with y up, x right).
    const float* f = eye[e].forward;
    const float* u = eye[e].up;
    const float right[3] = {f[1] * u[2] - f[2] * u[1], f[2] * u[0] - f[0] * u[2],
                            f[0] * u[1] - f[1] * u[0]};
    for (int i = 0; i < 3; ++i)
      cam.pos[i] = eye[e].pos[i] + static_cast<float>(view.offset_x_m) * right[i];
    // A longer focal length is a narrower frustum at the same near plane; MuJoCo sets its
    // sides from the viewport's aspect (square pixels).
    const double rows = view.height_px > 0 ? view.height_px : viewport_.height;
    const float shrink = static_cast<float>(rows / viewport_.height / view.focal_scale);
    cam.frustum_center = eye[e].frustum_center * shrink;
    cam.frustum_bottom = eye[e].frustum_bottom * shrink;
    cam.frustum_top = eye[e].frustum_top * shrink;
  }
}

void Renderer::RenderShiftedDepth(const sim::World& world, const SideView& view, cv::Mat* depth_m) {
  Stopwatch sw;
  const int full_ngeom = scene_.ngeom;
  saved_geoms_.assign(scene_.geoms, scene_.geoms + full_ngeom);
  // The main camera's frustum, moved: it holds a narrower one's too.
  const bool narrower = Narrower(view);
  CullToFrustum(world, all_geoms_, narrower ? view.offset_x_m : 0.0);
  if (!narrower) {  // a wider view: keep every geom
    std::copy(all_geoms_.begin(), all_geoms_.end(), scene_.geoms);
    scene_.ngeom = static_cast<int>(all_geoms_.size());
  }
  const mjvGLCamera eye[2] = {scene_.camera[0], scene_.camera[1]};
  PlaceSideView(eye, view);
  const mjrRect rect = ViewRect(view);
  // Flat shading: only depth is read, and the segmentation mode skips lighting and textures.
  scene_.flags[mjRND_SEGMENT] = 1;
  mjr_render(rect, &scene_, &context_);
  mjr_readPixels(nullptr, depth_buffer_.data(), rect, &context_);
  scene_.flags[mjRND_SEGMENT] = 0;
  scene_.camera[0] = eye[0];
  scene_.camera[1] = eye[1];
  std::copy(saved_geoms_.begin(), saved_geoms_.end(), scene_.geoms);
  scene_.ngeom = full_ngeom;
  LineariseDepth(rect, depth_m);
  timings_.projector_ms = sw.ElapsedMs();
}

void Renderer::RenderColorDepth(cv::Mat* bgr, cv::Mat* depth_m) {
  Stopwatch sw;
  const int w = viewport_.width, h = viewport_.height;
  scene_.flags[mjRND_SEGMENT] = 0;
  scene_.flags[mjRND_IDCOLOR] = 0;
  mjr_render(viewport_, &scene_, &context_);
  // One readback for both buffers: each glReadPixels waits for the rasteriser to finish.
  mjr_readPixels(rgb_buffer_.data(), depth_buffer_.data(), viewport_, &context_);
  // OpenGL's row 0 is the bottom: flip, and swap to OpenCV's BGR.
  cv::Mat rgb_gl(h, w, CV_8UC3, rgb_buffer_.data());
  cv::Mat flipped;
  cv::flip(rgb_gl, flipped, 0);
  cv::cvtColor(flipped, *bgr, cv::COLOR_RGB2BGR);
  timings_.rgb_ms = sw.Lap();
  LineariseDepth(depth_m);
  timings_.depth_ms = sw.Lap();
}

std::vector<int> Renderer::SegidToAgent(const sim::World& world) const {
  // segids index the scene as mjv_updateScene built it, before culling.
  std::vector<int> table(segid_count_, -1);
  for (const mjvGeom& g : all_geoms_) {
    if (g.objtype != mjOBJ_GEOM || g.objid < 0) continue;
    const int agent = world.AgentOfGeom(g.objid);
    table[g.segid] = agent >= 0 ? agent : kSceneOccluder;
  }
  return table;
}

void Renderer::ReadSegmentation(const mjrRect& rect, const std::vector<int>& segid_agent, cv::Mat* agent_index,
                                const std::vector<float>* segid_reflectance,
                                cv::Mat* ir_reflectance, const std::vector<uint8_t>* segid_hair,
                                cv::Mat* ir_hair) {
  const int w = rect.width, h = rect.height;
  mjr_readPixels(rgb_buffer_.data(), nullptr, rect, &context_);
  agent_index->create(h, w, CV_32S);
  if (ir_reflectance) ir_reflectance->create(h, w, CV_32F);
  if (ir_hair) ir_hair->create(h, w, CV_8U);
  if (ir_reflectance || ir_hair) {
    const int n = static_cast<int>(std::max(segid_reflectance ? segid_reflectance->size() : 0,
                                            segid_hair ? segid_hair->size() : 0));
    ParallelRows(h, [&](int row_begin, int row_end) {
      for (int r = row_begin; r < row_end; ++r) {
        const unsigned char* px = rgb_buffer_.data() + 3 * static_cast<size_t>(h - 1 - r) * w;
        float* refl = ir_reflectance ? ir_reflectance->ptr<float>(r) : nullptr;
        uint8_t* hair = ir_hair ? ir_hair->ptr<uint8_t>(r) : nullptr;
        for (int c = 0; c < w; ++c, px += 3) {
          const int id = px[0] + 256 * px[1] + 65536 * px[2] - 1;
          const bool known = id >= 0 && id < n;
          if (refl) refl[c] = known ? (*segid_reflectance)[id] : kBackgroundIrReflectance;
          if (hair) hair[c] = known ? (*segid_hair)[id] : 0;
        }
      }
    });
  }
  ParallelRows(h, [&](int row_begin, int row_end) {
    for (int r = row_begin; r < row_end; ++r) {
      const unsigned char* src = rgb_buffer_.data() + 3 * static_cast<size_t>(h - 1 - r) * w;
      int32_t* dst = agent_index->ptr<int32_t>(r);
      for (int c = 0; c < w; ++c) dst[c] = AgentAt(src + 3 * c, segid_agent);
    }
  });
}

void Renderer::RenderSegmentation(const sim::World& world, cv::Mat* agent_index,
                                  cv::Mat* ir_reflectance, cv::Mat* ir_hair,
                                  const SideView& view) {
  Stopwatch sw;
  const std::vector<int> segid_agent = SegidToAgent(world);
  std::vector<float> segid_reflectance;
  std::vector<uint8_t> segid_hair;
  if (ir_reflectance) segid_reflectance.assign(segid_count_, kBackgroundIrReflectance);
  if (ir_hair) segid_hair.assign(segid_count_, 0);
  for (const mjvGeom& g : all_geoms_) {
    if (g.objtype != mjOBJ_GEOM || g.objid < 0) continue;
    if (ir_reflectance) segid_reflectance[g.segid] = world.GeomIrReflectance(g.objid);
    if (ir_hair) segid_hair[g.segid] = world.GeomIsHair(g.objid) ? 1 : 0;
  }
  // Only agents and what can hide them: the floor and walls fill most of the image and change
  // no agent pixel (see World::GeomCanHideAgents). segid stays with each copied geom.
  const int full_ngeom = scene_.ngeom;
  saved_geoms_.assign(scene_.geoms, scene_.geoms + full_ngeom);
  // A side view culls against its own frustum (the main one's, moved: it holds a narrower one).
  const bool side = view.offset_x_m != 0.0 || view.focal_scale != 1.0 || view.width_px > 0 ||
                    view.height_px > 0;
  const bool narrower = Narrower(view);
  if (side && narrower) CullToFrustum(world, all_geoms_, view.offset_x_m);
  std::vector<mjvGeom> side_culled;
  if (side && narrower) side_culled.assign(scene_.geoms, scene_.geoms + scene_.ngeom);
  const std::vector<mjvGeom>& candidates = !side ? saved_geoms_ : narrower ? side_culled : all_geoms_;
  int k = 0;
  for (const mjvGeom& g : candidates) {
    if (g.objtype == mjOBJ_GEOM && g.objid >= 0 && !world.GeomCanHideAgents(g.objid)) continue;
    scene_.geoms[k++] = g;
  }
  scene_.ngeom = k;
  scene_.flags[mjRND_SEGMENT] = 1;
  scene_.flags[mjRND_IDCOLOR] = 1;
  const mjvGLCamera eye[2] = {scene_.camera[0], scene_.camera[1]};
  PlaceSideView(eye, view);
  const mjrRect rect = ViewRect(view);
  mjr_render(rect, &scene_, &context_);
  scene_.camera[0] = eye[0];
  scene_.camera[1] = eye[1];
  ReadSegmentation(rect, segid_agent, agent_index, &segid_reflectance, ir_reflectance, &segid_hair,
                   ir_hair);
  scene_.flags[mjRND_SEGMENT] = 0;
  scene_.flags[mjRND_IDCOLOR] = 0;
  std::copy(saved_geoms_.begin(), saved_geoms_.end(), scene_.geoms);
  scene_.ngeom = full_ngeom;
  timings_.segmentation_ms = sw.ElapsedMs();
}

// What the silhouette passes work from and give, for one agent (see AnnotateVisibility).
struct Renderer::AgentWindow {
  std::vector<int> geoms;  // indices into all_geoms_ (the scene before culling)
  PixelBox box{};          // conservative pixel box of the whole silhouette, not clipped
  bool in_view = false;    // box overlaps the image
  bool straddles = false;  // the body reaches behind the camera: the image is its box
  bool needs_pass = false;
  double far_z_m = 0.0;    // farthest camera z any point of the agent has
  int64_t silhouette_px = 0, in_image_px = 0;
  sim::BoxPx silhouette_box{0, 0, -1, -1};  // of the silhouette's pixels, not clipped
};

// Agents drawn together in one id render: their windows are pairwise disjoint and their union
// fits the offscreen buffer (at 1/scale resolution for a window larger than the buffer).
struct Renderer::SilhouettePass {
  std::vector<int> agents;
  PixelBox window;
  int scale = 1;
};

namespace {

int Width(const PixelBox& b) { return b.x1 - b.x0 + 1; }
int Height(const PixelBox& b) { return b.y1 - b.y0 + 1; }
PixelBox Unite(const PixelBox& a, const PixelBox& b) {
  return PixelBox{std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1),
                  std::max(a.y1, b.y1)};
}

// Visible pixels of each agent and their box, from the full segmentation, into `truth`; the
// visibility 0 until the silhouettes give it, -1 when they are not computed.
std::vector<int> CountVisiblePixels(const cv::Mat& agent_index, int w, int h, bool silhouettes,
                                    sim::TruthFrame* truth) {
  const int n_agents = static_cast<int>(truth->agents.size());
  std::vector<int> visible(n_agents, 0);
  std::vector<sim::BoxPx> boxes(n_agents, sim::BoxPx{w, h, -1, -1});
  for (int r = 0; r < h; ++r) {
    const int32_t* row = agent_index.ptr<int32_t>(r);
    for (int c = 0; c < w; ++c) {
      const int a = row[c];
      if (a < 0) continue;
      ++visible[a];
      sim::BoxPx& b = boxes[a];
      b.x0 = std::min(b.x0, c), b.x1 = std::max(b.x1, c);
      b.y0 = std::min(b.y0, r), b.y1 = std::max(b.y1, r);
    }
  }
  for (int a = 0; a < n_agents; ++a) {
    sim::AgentTruth& t = truth->agents[a];
    t.visible_px = visible[a];
    t.box = visible[a] > 0 ? boxes[a] : sim::BoxPx{};
    t.visibility = silhouettes ? 0.0 : -1.0;  // -1: not computed
  }
  return visible;
}

}  // namespace

void Renderer::AnnotateVisibility(const sim::World& world, const cv::Mat& agent_index,
                                  const cv::Mat& depth_m, sim::TruthFrame* truth,
                                  bool silhouettes) {
  Stopwatch sw;
  const std::vector<int> visible =
      CountVisiblePixels(agent_index, viewport_.width, viewport_.height, silhouettes, truth);
  timings_.visibility_passes = 0;
  if (!silhouettes) {
    timings_.visibility_ms = sw.ElapsedMs();
    return;
  }
  std::vector<AgentWindow> agents = SilhouetteWindows(world, static_cast<int>(visible.size()));
  MarkAgentsNeedingPasses(agent_index, depth_m, visible, &agents);
  const std::vector<SilhouettePass> passes = PackSilhouettePasses(agents);
  if (!passes.empty()) RenderSilhouettePasses(world, passes, &agents);
  for (size_t a = 0; a < agents.size(); ++a) {
    sim::AgentTruth& t = truth->agents[a];
    // Rasterising a window and the full image can differ on a few edge pixels: never let the
    // silhouette be smaller than what is seen.
    t.unoccluded_px = static_cast<int>(std::max<int64_t>(agents[a].in_image_px, visible[a]));
    t.silhouette_px = static_cast<int>(std::max<int64_t>(agents[a].silhouette_px, t.unoccluded_px));
    t.visibility = t.silhouette_px > 0 ? static_cast<double>(visible[a]) / t.silhouette_px : 0.0;
    t.truncated = agents[a].straddles || t.silhouette_px > t.unoccluded_px;
    // Unoccluded and inside the image, the silhouette is what is seen.
    t.amodal_box = agents[a].needs_pass ? agents[a].silhouette_box : t.box;
  }
  timings_.visibility_ms = sw.ElapsedMs();
  timings_.visibility_passes = static_cast<int>(passes.size());
}

// Each agent's geoms from the scene before culling (a silhouette may reach past the image), and
// its window: a conservative pixel box of its whole silhouette, on the image's pixel grid but not
// clipped to the image, from its geoms' bounding spheres (geom_rbound).
std::vector<Renderer::AgentWindow> Renderer::SilhouetteWindows(const sim::World& world,
                                                               int n_agents) const {
  std::vector<AgentWindow> agents(n_agents);
  for (size_t i = 0; i < all_geoms_.size(); ++i) {
    const mjvGeom& g = all_geoms_[i];
    if (g.objtype != mjOBJ_GEOM || g.objid < 0) continue;
    const int a = world.AgentOfGeom(g.objid);
    if (a >= 0) agents[a].geoms.push_back(static_cast<int>(i));
  }
  const Eigen::Isometry3d X_CW = world.X_WC().inverse();
  for (AgentWindow& agent : agents) BoundSilhouette(world, X_CW, &agent);
  return agents;
}

void Renderer::BoundSilhouette(const sim::World& world, const Eigen::Isometry3d& X_CW,
                               AgentWindow* agent) const {
  const mjModel* m = world.model();
  const mjData* d = const_cast<sim::World&>(world).data();
  double u0 = 1e18, v0 = 1e18, u1 = -1e18, v1 = -1e18;
  for (int i : agent->geoms) {
    const int gid = all_geoms_[i].objid;
    const Eigen::Vector3d c = X_CW * Eigen::Vector3d(d->geom_xpos[3 * gid],
                                                    d->geom_xpos[3 * gid + 1],
                                                    d->geom_xpos[3 * gid + 2]);
    const double rad = m->geom_rbound[gid];
    agent->far_z_m = std::max(agent->far_z_m, c.z() + rad);
    if (c.z() - rad <= near_m_) {
      agent->straddles = true;
      continue;
    }
    // Every point of the sphere has x ≤ c.x + r and c.z − r ≤ z ≤ c.z + r, so x/z is bounded
    // by the two quotients below (and likewise for the minimum and for y).
    const double zn = c.z() - rad, zf = c.z() + rad;
    const double x_hi = std::max((c.x() + rad) / zn, (c.x() + rad) / zf);
    const double x_lo = std::min((c.x() - rad) / zn, (c.x() - rad) / zf);
    const double y_hi = std::max((c.y() + rad) / zn, (c.y() + rad) / zf);
    const double y_lo = std::min((c.y() - rad) / zn, (c.y() - rad) / zf);
    u0 = std::min(u0, intrinsics_.fx * x_lo + intrinsics_.cx);
    u1 = std::max(u1, intrinsics_.fx * x_hi + intrinsics_.cx);
    v0 = std::min(v0, intrinsics_.fy * y_lo + intrinsics_.cy);
    v1 = std::max(v1, intrinsics_.fy * y_hi + intrinsics_.cy);
  }
  if (agent->geoms.empty()) return;
  // A body reaching behind the camera has no bounded silhouette: the image is its window.
  const PixelBox image{0, 0, viewport_.width - 1, viewport_.height - 1};
  const PixelBox b = agent->straddles ? image
                                      : PixelBox{static_cast<int>(std::floor(u0)) - 1,
                                                 static_cast<int>(std::floor(v0)) - 1,
                                                 static_cast<int>(std::ceil(u1)) + 1,
                                                 static_cast<int>(std::ceil(v1)) + 1};
  if (!b.Overlaps(image)) return;
  agent->box = b;
  agent->in_view = true;
}

// No pass is needed for an agent whose window lies inside the image and holds no pixel of another
// agent or of an occluder nearer than the agent's farthest point: nothing can hide any part of
// it, so its silhouette is what is seen. (The test only ever sends agents to a pass needlessly,
// never the other way.)
void Renderer::MarkAgentsNeedingPasses(const cv::Mat& agent_index, const cv::Mat& depth_m,
                                       const std::vector<int>& visible_px,
                                       std::vector<AgentWindow>* agents) const {
  const int w = viewport_.width, h = viewport_.height;
  for (int a = 0; a < static_cast<int>(agents->size()); ++a) {
    AgentWindow& agent = (*agents)[a];
    if (!agent.in_view) continue;
    const PixelBox& b = agent.box;
    agent.needs_pass = agent.straddles || b.x0 < 0 || b.y0 < 0 || b.x1 >= w || b.y1 >= h;
    const float z_far = static_cast<float>(agent.far_z_m);
    for (int r = b.y0; r <= b.y1 && !agent.needs_pass; ++r) {
      const int32_t* who = agent_index.ptr<int32_t>(r);
      const float* z = depth_m.ptr<float>(r);
      for (int c = b.x0; c <= b.x1; ++c) {
        if (who[c] != a && who[c] != -1 && z[c] < z_far) {
          agent.needs_pass = true;
          break;
        }
      }
    }
    if (!agent.needs_pass) agent.silhouette_px = agent.in_image_px = visible_px[a];
  }
}

// An agent whose window exceeds the offscreen buffer gets a pass of its own, rendered at 1/scale
// resolution; the others are packed greedily into passes whose members' windows are pairwise
// disjoint and whose union still fits the buffer.
std::vector<Renderer::SilhouettePass> Renderer::PackSilhouettePasses(
    const std::vector<AgentWindow>& agents) const {
  const int w = viewport_.width, h = viewport_.height;
  std::vector<SilhouettePass> passes;
  for (int a = 0; a < static_cast<int>(agents.size()); ++a) {
    if (!agents[a].needs_pass) continue;
    const PixelBox& b = agents[a].box;
    const int scale = std::max({1, (Width(b) + w - 1) / w, (Height(b) + h - 1) / h});
    bool placed = false;
    if (scale == 1) {
      for (SilhouettePass& p : passes) {
        if (p.scale != 1) continue;
        const PixelBox u = Unite(p.window, b);
        if (Width(u) > w || Height(u) > h) continue;
        if (std::any_of(p.agents.begin(), p.agents.end(),
                        [&](int o) { return agents[o].box.Overlaps(b); }))
          continue;
        p.agents.push_back(a);
        p.window = u;
        placed = true;
        break;
      }
    }
    if (!placed) passes.push_back({{a}, b, scale});
  }
  return passes;
}

// Id renders of the passes' agents alone; each pixel adds to its agent's silhouette, and to the
// part of it inside the image. The scene, cameras and flags are restored afterwards.
void Renderer::RenderSilhouettePasses(const sim::World& world,
                                      const std::vector<SilhouettePass>& passes,
                                      std::vector<AgentWindow>* agents) {
  const std::vector<int> segid_agent = SegidToAgent(world);
  const int full_ngeom = scene_.ngeom;
  saved_geoms_.assign(scene_.geoms, scene_.geoms + full_ngeom);
  const mjvGLCamera full[2] = {scene_.camera[0], scene_.camera[1]};
  scene_.flags[mjRND_SEGMENT] = 1;
  scene_.flags[mjRND_IDCOLOR] = 1;
  for (const SilhouettePass& pass : passes) {
    const mjrRect rect = DrawSilhouettePass(pass, full, *agents);
    CountSilhouettePixels(pass, rect, segid_agent, agents);
  }
  scene_.camera[0] = full[0];
  scene_.camera[1] = full[1];
  std::copy(saved_geoms_.begin(), saved_geoms_.end(), scene_.geoms);
  scene_.ngeom = full_ngeom;
  scene_.flags[mjRND_SEGMENT] = 0;
  scene_.flags[mjRND_IDCOLOR] = 0;
}

// The pass's window at 1/scale resolution: a viewport of its size and the frustum of the full
// cameras `full` narrowed (or widened) to it. mjr_render sets left/right to frustum_center ±
// half the viewport's aspect × height, so each window pixel is exactly an image pixel (scale 1).
mjrRect Renderer::DrawSilhouettePass(const SilhouettePass& pass, const mjvGLCamera full[2],
                                     const std::vector<AgentWindow>& agents) {
  const int w = viewport_.width, h = viewport_.height;
  int k = 0;
  for (int a : pass.agents)
    for (int i : agents[a].geoms) scene_.geoms[k++] = all_geoms_[i];
  scene_.ngeom = k;
  const int s = pass.scale;
  const PixelBox& win = pass.window;
  const mjrRect rect{0, 0, (Width(win) + s - 1) / s, (Height(win) + s - 1) / s};
  for (int e = 0; e < 2; ++e) {
    const float px = (full[e].frustum_top - full[e].frustum_bottom) / h;  // at near plane
    const float left = full[e].frustum_center - 0.5f * px * w;
    mjvGLCamera& cam = scene_.camera[e];
    cam.frustum_top = full[e].frustum_top - px * win.y0;
    cam.frustum_bottom = cam.frustum_top - px * s * rect.height;
    cam.frustum_center = left + px * (win.x0 + 0.5f * s * rect.width);
  }
  mjr_render(rect, &scene_, &context_);
  return rect;
}

void Renderer::CountSilhouettePixels(const SilhouettePass& pass, const mjrRect& rect,
                                     const std::vector<int>& segid_agent,
                                     std::vector<AgentWindow>* agents) {
  const int w = viewport_.width, h = viewport_.height;
  const int s = pass.scale;
  const PixelBox& win = pass.window;
  mjr_readPixels(rgb_buffer_.data(), nullptr, rect, &context_);
  for (int jb = 0; jb < rect.height; ++jb) {
    const int y = win.y0 + (rect.height - 1 - jb) * s;  // image row (OpenGL counts up)
    const unsigned char* row = rgb_buffer_.data() + 3 * static_cast<size_t>(jb) * rect.width;
    for (int i = 0; i < rect.width; ++i) {
      const int a = AgentAt(row + 3 * i, segid_agent);
      if (a < 0 || !(*agents)[a].needs_pass) continue;
      const int x = win.x0 + i * s;
      (*agents)[a].silhouette_px += s * s;
      sim::BoxPx& box = (*agents)[a].silhouette_box;
      if (box.empty()) box = {x, y, x, y};
      box.x0 = std::min(box.x0, x), box.y0 = std::min(box.y0, y);
      box.x1 = std::max(box.x1, x + s - 1), box.y1 = std::max(box.y1, y + s - 1);
      if (x >= 0 && x < w && y >= 0 && y < h) (*agents)[a].in_image_px += s * s;
    }
  }
}

}  // namespace crowdbench::render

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

struct PixelBox {
  int x0, y0, x1, y1;  // inclusive
  bool Overlaps(const PixelBox& o) const {
    return !(x1 < o.x0 || o.x1 < x0 || y1 < o.y0 || o.y1 < y0);
  }
};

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
  // Frustum culling: MuJoCo draws every geom, and each draw costs on a CPU rasteriser. A geom
  // whose bounding sphere lies wholly outside one side of the view frustum cannot touch a pixel,
  // so dropping it changes no image. (Planes have no bounding radius and always stay.)
  const mjModel* m = world.model();
  const Eigen::Isometry3d X_CW = world.camera().X_WC().inverse();
  const double ax = std::atan((0.5 * viewport_.width + 1) / intrinsics_.fx);
  const double ay = std::atan((0.5 * viewport_.height + 1) / intrinsics_.fy);
  const double cx = std::cos(ax), sx = std::sin(ax), cy = std::cos(ay), sy = std::sin(ay);
  segid_count_ = scene_.ngeom;
  int k = 0;
  for (int i = 0; i < scene_.ngeom; ++i) {
    const mjvGeom& g = scene_.geoms[i];
    bool keep = true;
    if (g.objtype == mjOBJ_GEOM && g.objid >= 0 && m->geom_rbound[g.objid] > 0) {
      const double r = m->geom_rbound[g.objid];
      const Eigen::Vector3d p = X_CW * Eigen::Vector3d(g.pos[0], g.pos[1], g.pos[2]);
      keep = p.z() > near_m_ - r && -p.x() * cx + p.z() * sx > -r && p.x() * cx + p.z() * sx > -r &&
             -p.y() * cy + p.z() * sy > -r && p.y() * cy + p.z() * sy > -r;
    }
    if (keep) scene_.geoms[k++] = g;
  }
  scene_.ngeom = k;
  timings_.scene_ms = sw.ElapsedMs();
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

  depth_m->create(h, w, CV_32F);
  const float n = static_cast<float>(near_m_), f = static_cast<float>(far_m_);
  const float k = 1.0f - n / f;
  ParallelRows(h, [&](int row_begin, int row_end) {
    for (int r = row_begin; r < row_end; ++r) {
      const float* src = depth_buffer_.data() + static_cast<size_t>(h - 1 - r) * w;
      float* dst = depth_m->ptr<float>(r);
      for (int c = 0; c < w; ++c) dst[c] = n / (1.0f - src[c] * k);
    }
  });
  timings_.depth_ms = sw.Lap();
}

std::vector<int> Renderer::SegidToAgent(const sim::World& world) const {
  // segids index the scene as mjv_updateScene built it, before culling.
  std::vector<int> table(segid_count_, -1);
  for (int i = 0; i < scene_.ngeom; ++i) {
    const mjvGeom& g = scene_.geoms[i];
    if (g.objtype == mjOBJ_GEOM && g.objid >= 0) table[g.segid] = world.AgentOfGeom(g.objid);
  }
  return table;
}

void Renderer::ReadSegmentation(const std::vector<int>& segid_agent, cv::Mat* agent_index) {
  const int w = viewport_.width, h = viewport_.height;
  mjr_readPixels(rgb_buffer_.data(), nullptr, viewport_, &context_);
  agent_index->create(h, w, CV_32S);
  const int nseg = static_cast<int>(segid_agent.size());
  ParallelRows(h, [&](int row_begin, int row_end) {
    for (int r = row_begin; r < row_end; ++r) {
      const unsigned char* src = rgb_buffer_.data() + 3 * static_cast<size_t>(h - 1 - r) * w;
      int32_t* dst = agent_index->ptr<int32_t>(r);
      for (int c = 0; c < w; ++c) {
        const int id = src[3 * c] + 256 * src[3 * c + 1] + 65536 * src[3 * c + 2] - 1;
        dst[c] = (id >= 0 && id < nseg) ? segid_agent[id] : -1;
      }
    }
  });
}

void Renderer::RenderSegmentation(const sim::World& world, cv::Mat* agent_index) {
  Stopwatch sw;
  const std::vector<int> segid_agent = SegidToAgent(world);
  // Only agents and what can hide them: the floor and walls fill most of the image and change
  // no agent pixel (see World::GeomCanHideAgents). segid stays with each copied geom.
  const int full_ngeom = scene_.ngeom;
  saved_geoms_.assign(scene_.geoms, scene_.geoms + full_ngeom);
  int k = 0;
  for (const mjvGeom& g : saved_geoms_) {
    if (g.objtype == mjOBJ_GEOM && g.objid >= 0 && !world.GeomCanHideAgents(g.objid)) continue;
    scene_.geoms[k++] = g;
  }
  scene_.ngeom = k;
  scene_.flags[mjRND_SEGMENT] = 1;
  scene_.flags[mjRND_IDCOLOR] = 1;
  mjr_render(viewport_, &scene_, &context_);
  ReadSegmentation(segid_agent, agent_index);
  scene_.flags[mjRND_SEGMENT] = 0;
  scene_.flags[mjRND_IDCOLOR] = 0;
  std::copy(saved_geoms_.begin(), saved_geoms_.end(), scene_.geoms);
  scene_.ngeom = full_ngeom;
  timings_.segmentation_ms = sw.ElapsedMs();
}

void Renderer::AnnotateVisibility(const sim::World& world, const cv::Mat& agent_index,
                                  sim::TruthFrame* truth, bool unoccluded_passes) {
  Stopwatch sw;
  const int w = viewport_.width, h = viewport_.height;
  const int n_agents = static_cast<int>(truth->agents.size());
  // Visible pixels and their box, from the full segmentation.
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
  if (!unoccluded_passes) {
    for (int a = 0; a < n_agents; ++a) {
      truth->agents[a].visible_px = visible[a];
      truth->agents[a].box = visible[a] > 0 ? boxes[a] : sim::BoxPx{};
    }
    timings_.visibility_ms = sw.ElapsedMs();
    timings_.visibility_passes = 0;
    return;
  }
  // Conservative image box of each agent from its geoms' bounding spheres (geom_rbound).
  const mjModel* m = world.model();
  const mjData* d = const_cast<sim::World&>(world).data();
  const Eigen::Isometry3d X_CW = world.camera().X_WC().inverse();
  std::vector<std::vector<int>> agent_geoms(n_agents);  // scene geom indices per agent
  for (int i = 0; i < scene_.ngeom; ++i) {
    const mjvGeom& g = scene_.geoms[i];
    if (g.objtype != mjOBJ_GEOM || g.objid < 0) continue;
    const int a = world.AgentOfGeom(g.objid);
    if (a >= 0) agent_geoms[a].push_back(i);
  }
  std::vector<PixelBox> projected(n_agents);
  std::vector<bool> in_view(n_agents, false);
  for (int a = 0; a < n_agents; ++a) {
    double u0 = 1e18, v0 = 1e18, u1 = -1e18, v1 = -1e18;
    bool behind = false, any_front = false;
    for (int i : agent_geoms[a]) {
      const int gid = scene_.geoms[i].objid;
      const Eigen::Vector3d c_W(d->geom_xpos[3 * gid], d->geom_xpos[3 * gid + 1],
                                d->geom_xpos[3 * gid + 2]);
      const double rad = m->geom_rbound[gid];
      const Eigen::Vector3d c = X_CW * c_W;
      if (c.z() - rad <= near_m_) {
        behind = true;
        continue;
      }
      any_front = true;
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
    if (!any_front) continue;
    if (behind) u0 = v0 = -1e9, u1 = v1 = 1e9;  // straddles the camera plane: whole image
    truth->agents[a].truncated = u0 < 0 || v0 < 0 || u1 > w - 1 || v1 > h - 1;
    PixelBox b{std::max(0, static_cast<int>(std::floor(u0)) - 1),
               std::max(0, static_cast<int>(std::floor(v0)) - 1),
               std::min(w - 1, static_cast<int>(std::ceil(u1)) + 1),
               std::min(h - 1, static_cast<int>(std::ceil(v1)) + 1)};
    if (b.x0 > b.x1 || b.y0 > b.y1) continue;
    projected[a] = b;
    in_view[a] = true;
  }
  // Greedy packing of agents into passes whose boxes are pairwise disjoint.
  std::vector<std::vector<int>> passes;
  for (int a = 0; a < n_agents; ++a) {
    if (!in_view[a]) continue;
    bool placed = false;
    for (auto& pass : passes) {
      if (std::none_of(pass.begin(), pass.end(),
                       [&](int o) { return projected[o].Overlaps(projected[a]); })) {
        pass.push_back(a);
        placed = true;
        break;
      }
    }
    if (!placed) passes.push_back({a});
  }
  std::vector<int> unoccluded(n_agents, 0);
  if (!passes.empty()) {
    const std::vector<int> segid_agent = SegidToAgent(world);
    const int full_ngeom = scene_.ngeom;
    saved_geoms_.assign(scene_.geoms, scene_.geoms + full_ngeom);
    const std::vector<mjvGeom>& saved = saved_geoms_;
    scene_.flags[mjRND_SEGMENT] = 1;
    scene_.flags[mjRND_IDCOLOR] = 1;
    for (const auto& pass : passes) {
      int k = 0;
      PixelBox u = projected[pass[0]];
      for (int a : pass) {
        for (int i : agent_geoms[a]) scene_.geoms[k++] = saved[i];
        u.x0 = std::min(u.x0, projected[a].x0), u.x1 = std::max(u.x1, projected[a].x1);
        u.y0 = std::min(u.y0, projected[a].y0), u.y1 = std::max(u.y1, projected[a].y1);
      }
      scene_.ngeom = k;
      mjr_render(viewport_, &scene_, &context_);
      // Read only the pass's box (OpenGL rows count from the bottom).
      const mjrRect rect{u.x0, h - 1 - u.y1, u.x1 - u.x0 + 1, u.y1 - u.y0 + 1};
      mjr_readPixels(rgb_buffer_.data(), nullptr, rect, &context_);
      const int n = rect.width * rect.height;
      for (int p = 0; p < n; ++p) {
        const unsigned char* px = rgb_buffer_.data() + 3 * p;
        const int id = px[0] + 256 * px[1] + 65536 * px[2] - 1;
        if (id >= 0 && id < static_cast<int>(segid_agent.size()) && segid_agent[id] >= 0)
          ++unoccluded[segid_agent[id]];
      }
    }
    std::copy(saved.begin(), saved.end(), scene_.geoms);
    scene_.ngeom = full_ngeom;
    scene_.flags[mjRND_SEGMENT] = 0;
    scene_.flags[mjRND_IDCOLOR] = 0;
  }
  for (int a = 0; a < n_agents; ++a) {
    sim::AgentTruth& t = truth->agents[a];
    t.visible_px = visible[a];
    t.unoccluded_px = std::max(unoccluded[a], visible[a]);
    t.visibility = t.unoccluded_px > 0 ? static_cast<double>(visible[a]) / t.unoccluded_px : 0.0;
    t.box = visible[a] > 0 ? boxes[a] : sim::BoxPx{};
  }
  timings_.visibility_ms = sw.ElapsedMs();
  timings_.visibility_passes = static_cast<int>(passes.size());
}

}  // namespace crowdbench::render

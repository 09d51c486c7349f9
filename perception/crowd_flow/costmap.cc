#include "perception/crowd_flow/costmap.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace crowdbench::perception::crowd_flow {

Costmap::Costmap(double resolution_m, const Eigen::Vector2d& origin_m, int width_cells,
                 int height_cells, uint8_t fill)
    : resolution_m_(resolution_m), origin_m_(origin_m), width_(width_cells), height_(height_cells) {
  CB_CHECK(resolution_m > 0 && std::isfinite(resolution_m),
           "costmap.resolution_m must be > 0, got " << resolution_m);
  CB_CHECK(origin_m.allFinite(), "costmap.origin_m must be finite");
  CB_CHECK(width_cells > 0 && height_cells > 0 && width_cells <= (1 << 14) &&
               height_cells <= (1 << 14),
           "costmap size must be in [1, 16384] cells a side, got " << width_cells << " × "
                                                                    << height_cells);
  data_.assign(static_cast<size_t>(width_) * height_, fill);
}

Costmap Costmap::Covering(const Eigen::Vector2d& min_m, const Eigen::Vector2d& max_m,
                          double resolution_m, uint8_t fill) {
  CB_CHECK(resolution_m > 0, "costmap.resolution_m must be > 0, got " << resolution_m);
  CB_CHECK((max_m.array() > min_m.array()).all(), "costmap extent: max_m must exceed min_m");
  const int w = static_cast<int>(std::ceil((max_m.x() - min_m.x()) / resolution_m - 1e-9));
  const int h = static_cast<int>(std::ceil((max_m.y() - min_m.y()) / resolution_m - 1e-9));
  return Costmap(resolution_m, min_m, std::max(w, 1), std::max(h, 1), fill);
}

bool Costmap::WorldToCell(const Eigen::Vector2d& p, int* cx, int* cy) const {
  const double fx = std::floor((p.x() - origin_m_.x()) / resolution_m_);
  const double fy = std::floor((p.y() - origin_m_.y()) / resolution_m_);
  // Clamped so that far points cannot overflow int; they stay outside the map.
  *cx = static_cast<int>(std::clamp(fx, -1e9, 1e9));
  *cy = static_cast<int>(std::clamp(fy, -1e9, 1e9));
  return InBounds(*cx, *cy);
}

Eigen::Vector2d Costmap::CellCenter(int cx, int cy) const {
  return origin_m_ + resolution_m_ * Eigen::Vector2d(cx + 0.5, cy + 0.5);
}

uint8_t Costmap::CostAt(const Eigen::Vector2d& p) const {
  int cx, cy;
  return WorldToCell(p, &cx, &cy) ? at(cx, cy) : kNoInformation;
}

void Costmap::Raise(int cx, int cy, uint8_t cost) {
  if (!InBounds(cx, cy)) return;
  uint8_t& c = data_[static_cast<size_t>(cy) * width_ + cx];
  c = std::max(c, cost);
}

void Costmap::RaytraceLine(const Eigen::Vector2d& a_m, const Eigen::Vector2d& b_m, uint8_t cost) {
  // Liang–Barsky clip to the map rectangle, so that far endpoints cost nothing.
  const Eigen::Vector2d lo = origin_m_;
  const Eigen::Vector2d hi = origin_m_ + resolution_m_ * Eigen::Vector2d(width_, height_);
  const Eigen::Vector2d d = b_m - a_m;
  double t0 = 0, t1 = 1;
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0) {
      if (a_m[k] < lo[k] || a_m[k] > hi[k]) return;
      continue;
    }
    double ta = (lo[k] - a_m[k]) / d[k], tb = (hi[k] - a_m[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
    if (t0 > t1) return;
  }
  int x0, y0, x1, y1;
  WorldToCell(a_m + t0 * d, &x0, &y0);
  WorldToCell(a_m + t1 * d, &x1, &y1);
  // Points on the far edge of the map floor to one past the last cell: pull them in.
  x0 = std::clamp(x0, 0, width_ - 1), x1 = std::clamp(x1, 0, width_ - 1);
  y0 = std::clamp(y0, 0, height_ - 1), y1 = std::clamp(y1, 0, height_ - 1);
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  for (;;) {
    Raise(x0, y0, cost);
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) err += dy, x0 += sx;
    if (e2 <= dx) err += dx, y0 += sy;
  }
}

void Costmap::FillPolygon(const Polygon2& poly, uint8_t cost) {
  if (poly.empty()) return;
  const size_t n = poly.size();
  // Scan lines through the cell centres, with PointInPolygon's crossing rule, so that a cell is
  // filled exactly when PointInPolygon(poly, centre) holds.
  double ymin = poly[0].y(), ymax = ymin;
  for (const auto& p : poly) ymin = std::min(ymin, p.y()), ymax = std::max(ymax, p.y());
  // Indices clamped as doubles first: a far vertex must not overflow the cast.
  auto index = [](double v, int lo, int hi) {
    return static_cast<int>(std::clamp(v, static_cast<double>(lo), static_cast<double>(hi)));
  };
  const int cy0 = index(std::floor((ymin - origin_m_.y()) / resolution_m_), 0, height_);
  const int cy1 = index(std::floor((ymax - origin_m_.y()) / resolution_m_), -1, height_ - 1);
  std::vector<double> xs;
  for (int cy = cy0; cy <= cy1; ++cy) {
    const double y = origin_m_.y() + (cy + 0.5) * resolution_m_;
    xs.clear();
    for (size_t i = 0, j = n - 1; i < n; j = i++) {
      const Eigen::Vector2d &a = poly[i], &b = poly[j];
      if ((a.y() > y) != (b.y() > y))
        xs.push_back((b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x());
    }
    std::sort(xs.begin(), xs.end());
    for (size_t k = 0; k + 1 < xs.size(); k += 2) {
      // Centres x_c with xs[k] ≤ x_c < xs[k+1], x_c = origin + (cx + ½)·res.
      const int b = index(std::ceil((xs[k] - origin_m_.x()) / resolution_m_ - 0.5), 0, width_);
      const int e =
          index(std::ceil((xs[k + 1] - origin_m_.x()) / resolution_m_ - 0.5), 0, width_);
      for (int cx = b; cx < e; ++cx) Raise(cx, cy, cost);
    }
  }
  for (size_t i = 0, j = n - 1; i < n; j = i++) RaytraceLine(poly[j], poly[i], cost);
}

void Costmap::MaxWith(const Costmap& layer) {
  CB_CHECK(layer.width_ == width_ && layer.height_ == height_ &&
               layer.resolution_m_ == resolution_m_ && layer.origin_m_ == origin_m_,
           "costmap: MaxWith needs a layer of the same geometry");
  for (size_t i = 0; i < data_.size(); ++i) data_[i] = std::max(data_[i], layer.data_[i]);
}

int Costmap::CountAtLeast(uint8_t min_cost) const {
  return static_cast<int>(
      std::count_if(data_.begin(), data_.end(), [&](uint8_t c) { return c >= min_cost; }));
}

}  // namespace crowdbench::perception::crowd_flow

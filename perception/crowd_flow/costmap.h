#pragma once
// Ground-plane costmap: the grid that Alg. 2 of seed 000 marks lethal and that the group personal
// space (Ch. 5) fills with graded costs.
//
// Frame: the ground-plane frame G (x, y in metres). Cell (cx, cy) covers
// [origin.x + cx·res, origin.x + (cx+1)·res) × [origin.y + cy·res, …): origin_m is the outer corner
// of cell (0, 0), rows run along +y, as in ROS costmap_2d. Costs are uint8 with costmap_2d's
// special values; writes keep the larger of the old and new cost (costmap_2d's max-combining
// layers), so layers may be drawn in any order. One Costmap is one layer; MaxWith() combines them.

#include <cstdint>
#include <vector>

#include "perception/crowd_flow/polygon.h"

namespace crowdbench::perception::crowd_flow {

class Costmap {
 public:
  static constexpr uint8_t kFree = 0;
  static constexpr uint8_t kInscribed = 253;
  static constexpr uint8_t kLethal = 254;
  static constexpr uint8_t kNoInformation = 255;

  /// @throws crowdbench::Error unless resolution_m > 0 and the size is positive and ≤ 2^14 a side.
  Costmap(double resolution_m, const Eigen::Vector2d& origin_m, int width_cells, int height_cells,
          uint8_t fill = kFree);
  /// The smallest map of cells resolution_m wide that covers [min_m, max_m].
  static Costmap Covering(const Eigen::Vector2d& min_m, const Eigen::Vector2d& max_m,
                          double resolution_m, uint8_t fill = kFree);

  double resolution_m() const { return resolution_m_; }
  const Eigen::Vector2d& origin_m() const { return origin_m_; }
  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<uint8_t>& data() const { return data_; }  ///< Row-major, row = cy.

  bool InBounds(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < width_ && cy < height_; }
  uint8_t at(int cx, int cy) const { return data_[static_cast<size_t>(cy) * width_ + cx]; }
  /// Cost of the cell holding p; kNoInformation outside the map.
  uint8_t CostAt(const Eigen::Vector2d& p_m) const;
  /// Cell holding p (floor); false when outside the map (the indices are still written).
  bool WorldToCell(const Eigen::Vector2d& p_m, int* cx, int* cy) const;
  Eigen::Vector2d CellCenter(int cx, int cy) const;

  /// cost := max(cost, c) at one cell; ignored outside the map.
  void Raise(int cx, int cy, uint8_t cost);
  /// Raises every cell the segment a–b passes through from a's cell to b's cell (Bresenham
  /// between the two cells, as costmap_2d's raytraceLine; the paper's "raytrace", Alg. 2), the
  /// part of the segment outside the map clipped away.
  void RaytraceLine(const Eigen::Vector2d& a_m, const Eigen::Vector2d& b_m, uint8_t cost);
  /// Raises every cell whose centre lies inside the polygon (even–odd, Alg. 2: "Cell_centers in
  /// cost map inside Polygon_final = Lethal") and every cell its edges pass through (the
  /// raytraced boundary, so thin polygons still leave a mark).
  void FillPolygon(const Polygon2& polygon_m, uint8_t cost);
  /// Cell-wise max with a layer of the same geometry. @throws crowdbench::Error otherwise.
  void MaxWith(const Costmap& layer);
  /// Cells whose cost is ≥ min_cost (kNoInformation counts only when min_cost is 255).
  int CountAtLeast(uint8_t min_cost) const;

 private:
  double resolution_m_;
  Eigen::Vector2d origin_m_;
  int width_, height_;
  std::vector<uint8_t> data_;
};

}  // namespace crowdbench::perception::crowd_flow

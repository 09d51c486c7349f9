#pragma once
// The static world: a rectangular hall with a floor, four walls and round pillars.
//
// Output: MJCF fragments (assets and worldbody children) that sim::World splices into the model
// it builds, plus the geometry the crowd needs to keep off (walls, pillars).
// Frame: world W, z up, floor at z = 0; the hall spans [min_m, max_m] in x and y.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "common/config.h"
#include "common/geometry.h"

namespace crowdbench::scenes {

struct Pillar {
  Eigen::Vector2d center_m{0.0, 0.0};
  double radius_m = 0.3;

  void Serialize(config::Archive& a) {
    a.Visit({"center_m", "centre of the pillar on the floor"}, &center_m);
    a.Visit({"radius_m", "radius of the cylinder"}, &radius_m, config::OpenClosed(0, 5));
  }
};

/// The smallest hall side (m).
inline constexpr double kMinHallSize_m = 0.5;

struct HallConfig {
  Eigen::Vector2d min_m{-2.0, -8.0};  ///< Hall corner with the smallest x and y.
  Eigen::Vector2d max_m{18.0, 8.0};   ///< Opposite corner.
  double wall_height_m = 3.0;
  double wall_thickness_m = 0.2;
  std::vector<Pillar> pillars;
  bool shadows = false;  ///< Shadow maps cost ~3× frame time on a CPU renderer: off by default.

  /// Whether `p` lies strictly inside the floor rectangle.
  bool Inside(const Eigen::Vector2d& p) const {
    return InsideBoxOpen(p, min_m, max_m);
  }
  /// The keys `hall` (the rectangle and walls) and `pillars`.
  void Serialize(config::Archive& a);
};

struct MjcfFragments {
  std::string assets;     ///< Children of <asset>.
  std::string worldbody;  ///< Children of <worldbody>.
};

/// @throws Error if the hall is degenerate or a pillar lies outside it.
MjcfFragments HallMjcf(const HallConfig& config);

/// Radius that bounds the whole hall from its centre (m); used to pin MuJoCo's stat.extent.
double HallExtent(const HallConfig& config);

}  // namespace crowdbench::scenes

#include "perception/crowd_flow/personal_space.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace crowdbench::perception::crowd_flow {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

void PersonalSpaceConfig::Validate() const {
  CB_CHECK(min_sigma_head_m > 0, "personal_space.min_sigma_head_m must be > 0, got "
                                     << min_sigma_head_m);
  CB_CHECK(sigma_head_per_speed_s >= 0, "personal_space.sigma_head_per_speed_s must be ≥ 0, got "
                                            << sigma_head_per_speed_s);
  CB_CHECK(side_ratio > 0 && rear_ratio > 0,
           "personal_space.side_ratio and rear_ratio must be > 0, got " << side_ratio << ", "
                                                                         << rear_ratio);
  CB_CHECK(negligible_value > 0 && negligible_value < 1,
           "personal_space.negligible_value must be in (0, 1), got " << negligible_value);
  CB_CHECK(levels >= 1 && levels <= 250, "personal_space.levels must be in [1, 250], got "
                                             << levels);
  CB_CHECK(contour_samples >= 8 && contour_samples <= 4096,
           "personal_space.contour_samples must be in [8, 4096], got " << contour_samples);
  CB_CHECK(max_cost >= 1 && max_cost < Costmap::kLethal,
           "personal_space.max_cost must be in [1, 253], got " << int{max_cost});
  CB_CHECK(individual_bandwidth_m > 0, "personal_space.individual_bandwidth_m must be > 0, got "
                                           << individual_bandwidth_m);
}

KirbySigmas KirbySigmasForSpeed(double speed_mps, const PersonalSpaceConfig& c) {
  const double head = std::max(c.min_sigma_head_m, c.sigma_head_per_speed_s * std::abs(speed_mps));
  return {head, c.side_ratio * head, c.rear_ratio * head};
}

double KirbyValue(const Eigen::Vector2d& d, double heading_rad, double speed_mps,
                  const PersonalSpaceConfig& c) {
  const KirbySigmas s = KirbySigmasForSpeed(speed_mps, c);
  const Eigen::Vector2d ahead(std::cos(heading_rad), std::sin(heading_rad));
  const double u = d.dot(ahead);                                // along the heading
  const double w = -d.x() * ahead.y() + d.y() * ahead.x();      // to the left of it
  const double sigma = u > 0 ? s.head_m : s.rear_m;
  return std::exp(-(u * u / (2 * sigma * sigma) + w * w / (2 * s.side_m * s.side_m)));
}

Polygon2 KirbyIsoContour(const Eigen::Vector2d& person_m, double heading_rad, double speed_mps,
                         double level, const PersonalSpaceConfig& c) {
  CB_CHECK(level > 0 && level < 1, "personal_space: iso-contour level must be in (0, 1), got "
                                       << level);
  const KirbySigmas s = KirbySigmasForSpeed(speed_mps, c);
  // Along direction φ from the heading, f = exp(−r²(cos²φ/(2σ²) + sin²φ/(2σ_s²))) = level.
  const double k = -2.0 * std::log(level);
  Polygon2 contour;
  contour.reserve(c.contour_samples);
  for (int i = 0; i < c.contour_samples; ++i) {
    const double phi = 2 * kPi * i / c.contour_samples;
    const double cp = std::cos(phi), sp = std::sin(phi);
    const double sigma = cp > 0 ? s.head_m : s.rear_m;
    const double r = std::sqrt(k / (cp * cp / (sigma * sigma) + sp * sp / (s.side_m * s.side_m)));
    contour.push_back(person_m +
                      r * Eigen::Vector2d(std::cos(heading_rad + phi), std::sin(heading_rad + phi)));
  }
  return contour;
}

std::vector<Individual> FindIndividuals(const std::vector<Eigen::Vector2d>& pts,
                                        double bandwidth_m) {
  CB_CHECK(bandwidth_m > 0, "personal_space: bandwidth_m must be > 0, got " << bandwidth_m);
  const double h2 = bandwidth_m * bandwidth_m;
  std::vector<Eigen::Vector2d> modes;
  auto near_mode = [&](const Eigen::Vector2d& p, double r2) {
    return std::any_of(modes.begin(), modes.end(),
                       [&](const Eigen::Vector2d& m) { return (m - p).squaredNorm() <= r2; });
  };
  for (const Eigen::Vector2d& seed : pts) {
    if (near_mode(seed, h2)) continue;  // already explained by a mode
    Eigen::Vector2d m = seed;
    for (int iter = 0; iter < 100; ++iter) {
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      int count = 0;
      for (const auto& p : pts)
        if ((p - m).squaredNorm() <= h2) sum += p, ++count;
      if (count == 0) break;
      const Eigen::Vector2d next = sum / count;
      const bool done = (next - m).squaredNorm() < 1e-12;
      m = next;
      if (done) break;
    }
    if (!near_mode(m, 0.25 * h2)) modes.push_back(m);
  }
  std::vector<Individual> out(modes.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    size_t best = 0;
    for (size_t k = 1; k < modes.size(); ++k)
      if ((pts[i] - modes[k]).squaredNorm() < (pts[i] - modes[best]).squaredNorm()) best = k;
    out[best].members.push_back(static_cast<int>(i));
    out[best].centroid_m += pts[i];
  }
  std::vector<Individual> kept;
  for (Individual& ind : out) {
    if (ind.members.empty()) continue;
    ind.centroid_m /= static_cast<double>(ind.members.size());
    kept.push_back(std::move(ind));
  }
  return kept;
}

GroupPersonalSpace BuildGroupPersonalSpace(const std::vector<Eigen::Vector2d>& individuals_m,
                                           const Eigen::Vector2d& velocity_mps,
                                           const PersonalSpaceConfig& c) {
  c.Validate();
  CB_CHECK(velocity_mps.allFinite(), "personal_space: group velocity must be finite");
  GroupPersonalSpace out;
  out.individuals_m = individuals_m;
  out.velocity_mps = velocity_mps;
  if (individuals_m.empty()) return out;
  // A group standing still has no heading: +x of G is taken (its space is then σ_h = 0.5 m
  // towards +x and σ_r = 0.25 m towards −x; DBSCAN never reports such a group, Sec. 3.3).
  const double speed = velocity_mps.norm();
  const double heading = speed > 0 ? std::atan2(velocity_mps.y(), velocity_mps.x()) : 0.0;
  for (int k = 0; k < c.levels; ++k) {
    const double level = c.negligible_value + k * (1.0 - c.negligible_value) / c.levels;
    std::vector<Eigen::Vector2d> all;
    for (const auto& p : individuals_m) {
      const Polygon2 contour = KirbyIsoContour(p, heading, speed, level, c);
      all.insert(all.end(), contour.begin(), contour.end());
    }
    out.levels.push_back(level);
    out.hulls_m.push_back(ConvexHull(std::move(all)));  // Ch. 5: convex hull of the iso-contours
  }
  return out;
}

GroupPersonalSpace BuildGroupPersonalSpaceFromPoints(const std::vector<Eigen::Vector2d>& points_m,
                                                     const Eigen::Vector2d& velocity_mps,
                                                     const PersonalSpaceConfig& c) {
  c.Validate();
  std::vector<Eigen::Vector2d> centroids;
  for (const Individual& ind : FindIndividuals(points_m, c.individual_bandwidth_m))
    centroids.push_back(ind.centroid_m);
  return BuildGroupPersonalSpace(centroids, velocity_mps, c);
}

uint8_t LevelCost(double level, const PersonalSpaceConfig& c) {
  const double cost = std::round(std::clamp(level, 0.0, 1.0) * c.max_cost);
  return static_cast<uint8_t>(std::max(1.0, cost));
}

void RasterizePersonalSpace(const GroupPersonalSpace& space, const PersonalSpaceConfig& c,
                            Costmap* layer) {
  CB_CHECK(layer != nullptr, "personal_space: layer must not be null");
  CB_CHECK(space.levels.size() == space.hulls_m.size(), "personal_space: levels and hulls differ");
  for (size_t k = 0; k < space.levels.size(); ++k)
    layer->FillPolygon(space.hulls_m[k], LevelCost(space.levels[k], c));
}

}  // namespace crowdbench::perception::crowd_flow

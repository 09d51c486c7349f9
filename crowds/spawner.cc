#include "crowds/spawner.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "common/error.h"
#include "crowds/kinds.h"

namespace crowdbench::crowds {
namespace {

Eigen::Vector3f HsvToRgb(double h, double s, double v) {
  const double c = v * s, hp = std::fmod(h, 1.0) * 6.0, x = c * (1 - std::fabs(std::fmod(hp, 2.0) - 1));
  double r = 0, g = 0, b = 0;
  if (hp < 1) r = c, g = x;
  else if (hp < 2) r = x, g = c;
  else if (hp < 3) g = c, b = x;
  else if (hp < 4) g = x, b = c;
  else if (hp < 5) r = x, b = c;
  else r = c, b = x;
  const double m = v - c;
  return Eigen::Vector3f(r + m, g + m, b + m);
}

/// A footprint disc on the floor: centre and radius (m).
using Disc = std::pair<Eigen::Vector2d, double>;

/// The discs of an agent standing at its first point, facing the second.
std::vector<Disc> Discs(const AgentSpec& a) {
  std::vector<Disc> out;
  Eigen::Vector2d f(1, 0);
  if (a.path_m.size() > 1 && (a.path_m[1] - a.path_m[0]).norm() > 1e-9)
    f = (a.path_m[1] - a.path_m[0]).normalized();
  for (const FootprintDisc& d : Footprint(a.kind, a.height_m))
    out.emplace_back(a.path_m[0] + d.forward_m * f, d.radius_m);
  return out;
}

bool Inside(const std::vector<Disc>& discs, const SpawnerConfig& c) {
  for (const auto& [q, r] : discs)
    if ((q.array() - r < c.region_min_m.array()).any() || (q.array() + r > c.region_max_m.array()).any())
      return false;
  return true;
}

/// The footprints placed so far, found by a hash grid of their first points: a candidate disc
/// is compared with the agents whose first point lies within kNear_m of it only, so a try costs
/// the neighbours, not the whole crowd (thousands of tries per agent once the region jams).
class Placed {
 public:
  static constexpr double kNear_m = 2.0;
  static constexpr double kGap_m = 0.02;  ///< Clearance between footprints.

  void Add(const Eigen::Vector2d& first_point, std::vector<Disc> discs) {
    cells_[Key(Cell(first_point.x()), Cell(first_point.y()))].push_back(discs_.size());
    first_.push_back(first_point);
    discs_.push_back(std::move(discs));
  }
  /// No disc within kGap_m of a placed one.
  bool Clear(const std::vector<Disc>& mine) const {
    for (const auto& [q, r] : mine) {
      bool hit = false;
      ForNear(q, [&](size_t j) {
        for (const auto& [qo, ro] : discs_[j]) hit = hit || (qo - q).norm() < r + ro + kGap_m;
      });
      if (hit) return false;
    }
    return true;
  }
  /// The deepest overlap (clearance included) with a placed disc; 0 when clear.
  double Overlap(const std::vector<Disc>& mine) const {
    double worst = 0.0;
    for (const auto& [q, r] : mine)
      ForNear(q, [&](size_t j) {
        for (const auto& [qo, ro] : discs_[j]) worst = std::max(worst, r + ro + kGap_m - (qo - q).norm());
      });
    return worst;
  }

 private:
  static int64_t Cell(double v) { return static_cast<int64_t>(std::floor(v / kNear_m)); }
  static int64_t Key(int64_t cx, int64_t cy) { return cx * 1000003 + cy; }
  /// fn(j) for every placed agent j whose first point lies within kNear_m of q (cells of
  /// kNear_m: such a point is in q's cell or a neighbouring one).
  template <typename Fn>
  void ForNear(const Eigen::Vector2d& q, Fn&& fn) const {
    const int64_t cx = Cell(q.x()), cy = Cell(q.y());
    for (int64_t x = cx - 1; x <= cx + 1; ++x)
      for (int64_t y = cy - 1; y <= cy + 1; ++y) {
        const auto it = cells_.find(Key(x, y));
        if (it == cells_.end()) continue;
        for (const size_t j : it->second)
          if ((first_[j] - q).norm() <= kNear_m) fn(j);
      }
  }
  std::vector<Eigen::Vector2d> first_;
  std::vector<std::vector<Disc>> discs_;
  std::unordered_map<int64_t, std::vector<size_t>> cells_;
};

}  // namespace

Appearance RandomAppearance(Rng& rng) {
  static const Eigen::Vector3f kSkin[] = {
      {0.96f, 0.80f, 0.69f}, {0.89f, 0.69f, 0.55f}, {0.78f, 0.57f, 0.42f},
      {0.63f, 0.44f, 0.31f}, {0.45f, 0.30f, 0.21f}, {0.33f, 0.22f, 0.15f}};
  Appearance a;
  a.shirt_rgb = HsvToRgb(rng.Uniform(), rng.Uniform(0.35, 0.9), rng.Uniform(0.35, 0.95));
  a.trousers_rgb = HsvToRgb(rng.Uniform(), rng.Uniform(0.1, 0.6), rng.Uniform(0.12, 0.5));
  a.skin_rgb = kSkin[static_cast<int>(rng.Uniform() * 6) % 6];
  // Natural hair colours, near-black (the commonest) to blond and grey.
  static const Eigen::Vector3f kHair[] = {
      {0.03f, 0.025f, 0.02f}, {0.06f, 0.04f, 0.03f}, {0.14f, 0.09f, 0.05f},
      {0.30f, 0.19f, 0.10f},  {0.55f, 0.42f, 0.25f}, {0.45f, 0.18f, 0.08f},
      {0.62f, 0.60f, 0.58f},  {0.09f, 0.06f, 0.04f}};
  a.hair_rgb = kHair[static_cast<int>(rng.Uniform() * 8) % 8];
  // Clothing pattern: half plain, a quarter checks, a quarter speckle.
  const double p = rng.Uniform();
  a.pattern = p < 0.5 ? 0 : p < 0.75 ? 1 : 2;
  return a;
}

std::vector<AgentSpec> SpawnAgents(const SpawnerConfig& c, uint64_t seed) {
  CB_CHECK(c.count >= 0, "spawner.count must be >= 0");
  const Eigen::Vector2d size = c.region_max_m - c.region_min_m;
  CB_CHECK(size.x() > 0 && size.y() > 0, "spawner.region_m: max must exceed min in x and y");
  CB_CHECK(size.norm() > c.min_leg_m, "spawner.region_m is too small for walks of "
                                          << c.min_leg_m << " m");
  double total = 0.0;
  for (double w : c.kind_weights) total += w;
  CB_CHECK(total > 0.0, "spawner.kinds needs a positive weight");
  Rng rng(seed);
  std::vector<AgentSpec> out;
  Placed placed;
  for (int i = 0; i < c.count; ++i) {
    AgentSpec s;
    s.id = c.first_id + i;
    s.motion = c.motion;
    // Social-force walkers turn 0.5 m inside the region's edge (a wall there keeps them off
    // any point closer to it).
    const double inset = c.motion == Motion::kSocialForce
                             ? std::min(0.5, 0.25 * std::min(size.x(), size.y()))
                             : 0.0;
    auto point = [&] {
      return Eigen::Vector2d(rng.Uniform(c.region_min_m.x() + inset, c.region_max_m.x() - inset),
                             rng.Uniform(c.region_min_m.y() + inset, c.region_max_m.y() - inset));
    };
    Eigen::Vector2d a = point(), b = point();
    for (int tries = 0; (b - a).norm() < c.min_leg_m; ++tries) {
      CB_CHECK(tries < 10000, "spawner: cannot draw walks of " << c.min_leg_m
                                                                << " m inside the region");
      a = point(), b = point();
    }
    s.path_m = {a, b};
    s.end = PathEnd::kBounce;
    s.speed_mps = std::clamp(rng.Normal(c.speed_mean_mps, c.speed_sd_mps), 0.5, 2.0);
    s.height_m = std::clamp(rng.Normal(c.height_mean_m, c.height_sd_m), 1.45, 2.0);
    s.appearance = RandomAppearance(rng);
    if (total != c.kind_weights[0]) {  // a mix of kinds: a separate draw, so person-only
      double u = rng.Uniform() * total;  // crowds keep their numbers
      for (int k = 0; k < kAgentKindCount; ++k)
        if (c.kind_weights[k] > 0.0 && (u -= c.kind_weights[k]) < 0.0) {
          s.kind = static_cast<AgentKind>(k);
          break;
        }
      if (s.kind != AgentKind::kPerson) {
        const KindProfile& p = Profile(s.kind);
        s.height_m = std::clamp(rng.Normal(p.height_mean_m, p.height_sd_m), p.height_min_m, p.height_max_m);
        s.speed_mps = p.walks ? std::clamp(rng.Normal(p.speed_mean_mps, p.speed_sd_mps),
                                           p.speed_min_mps, p.speed_max_mps)
                              : 0.0;
        if (!p.walks) s.path_m = {a};
      }
      s.second_appearance = RandomAppearance(rng);
    }
    if (c.motion == Motion::kSocialForce) {
      // Start on free floor: the first point is redrawn until the footprint (facing the
      // second point) clears every earlier agent's by 2 cm and lies inside the region. Past
      // 2000 tries (random placement jams near 2 persons/m²) it takes the spot with the least
      // overlap; the crowd pushes such agents apart before the first frame.
      Eigen::Vector2d best = s.path_m[0];
      std::vector<Disc> mine = Discs(s);
      double best_overlap = Inside(mine, c) ? placed.Overlap(mine) : 1e9;
      for (int tries = 0; tries < 2000 && !(Inside(mine, c) && placed.Clear(mine)); ++tries) {
        s.path_m[0] = point();
        mine = Discs(s);
        if (!Inside(mine, c)) continue;
        const double o = placed.Overlap(mine);
        if (o < best_overlap) best_overlap = o, best = s.path_m[0];
      }
      if (!(Inside(mine, c) && placed.Clear(mine))) {
        CB_CHECK(best_overlap < 1e9, "spawner: the region is too small for agent " << i);
        s.path_m[0] = best;
        mine = Discs(s);
      }
      placed.Add(s.path_m[0], std::move(mine));
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace crowdbench::crowds

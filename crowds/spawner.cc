#include "crowds/spawner.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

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
  Rng rng(seed);
  std::vector<AgentSpec> out;
  for (int i = 0; i < c.count; ++i) {
    AgentSpec s;
    s.id = c.first_id + i;
    auto point = [&] {
      return Eigen::Vector2d(rng.Uniform(c.region_min_m.x(), c.region_max_m.x()),
                             rng.Uniform(c.region_min_m.y(), c.region_max_m.y()));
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
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace crowdbench::crowds

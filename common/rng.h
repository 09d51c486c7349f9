#pragma once
// Deterministic random numbers, one stream per concern (crowd, spawner, sensor noise, …), each
// derived from the scenario seed and the concern's name, so that switching one effect on or off
// never moves another. The generators are written out here (not std:: distributions) so that the
// same seed gives the same numbers with any standard library.

#include <cmath>
#include <cstdint>
#include <string_view>

namespace crowdbench {

/// SplitMix64 finaliser: a good 64-bit mixing function.
constexpr uint64_t Mix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Seed of the stream `concern` (e.g. "sensor", "spawner") under the scenario seed.
constexpr uint64_t StreamSeed(uint64_t scenario_seed, std::string_view concern) {
  uint64_t h = 0xCBF29CE484222325ull;  // FNV-1a of the name
  for (char c : concern) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001B3ull;
  return Mix64(scenario_seed ^ Mix64(h));
}

/// xoshiro256** generator with uniform and normal draws.
class Rng {
 public:
  explicit Rng(uint64_t seed) {
    for (auto& s : s_) s = seed = Mix64(seed);
  }
  uint64_t Next() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  /// Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// Standard normal (Box–Muller, both values used).
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = Uniform();
    while (u1 <= 0.0) u1 = Uniform();
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }
  double Normal(double mean, double sd) { return mean + sd * Normal(); }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace crowdbench

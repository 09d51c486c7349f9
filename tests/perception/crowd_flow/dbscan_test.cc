#include "perception/crowd_flow/dbscan.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "common/error.h"
#include "common/rng.h"
#include "common/stopwatch.h"

namespace crowdbench::perception::crowd_flow {
namespace {

constexpr double kDt = 0.1;  // s between the two frames of a flow vector

FlowVector Vec(double x, double y, double vx, double vy) {
  return {{x, y}, {x + vx * kDt, y + vy * kDt}};
}

// Groups of people-like blobs walking in a few shared directions (so that groups of one heading
// touch and border vectors have cores of two clusters around them), noise, and static floor.
std::vector<FlowVector> RandomFlow(uint64_t seed, int groups, int per_group, int noise,
                                   int static_count, double extent_m) {
  Rng rng(seed);
  std::vector<FlowVector> out;
  for (int g = 0; g < groups; ++g) {
    const Eigen::Vector2d c(rng.Uniform(0, extent_m), rng.Uniform(0, extent_m * 0.8));
    const double heading = (static_cast<int>(rng.Uniform() * 4)) * M_PI / 2 + rng.Normal(0, 0.1);
    const double speed = rng.Uniform(0.6, 1.6);
    const double spread = rng.Uniform(0.2, 0.8);
    for (int k = 0; k < per_group; ++k) {
      const double h = heading + rng.Normal(0, 0.15), s = speed + rng.Normal(0, 0.1);
      out.push_back(Vec(c.x() + rng.Normal(0, spread), c.y() + rng.Normal(0, spread),
                        s * std::cos(h), s * std::sin(h)));
    }
  }
  for (int k = 0; k < noise; ++k) {
    const double h = rng.Uniform(-M_PI, M_PI), s = rng.Uniform(0.3, 2.0);
    out.push_back(Vec(rng.Uniform(0, extent_m), rng.Uniform(0, extent_m * 0.8), s * std::cos(h),
                      s * std::sin(h)));
  }
  for (int k = 0; k < static_count; ++k)
    out.push_back(Vec(rng.Uniform(0, extent_m), rng.Uniform(0, extent_m * 0.8),
                      rng.Normal(0, 0.05), rng.Normal(0, 0.05)));
  // Shuffle so that index order is unrelated to the groups.
  for (size_t i = out.size(); i > 1; --i)
    std::swap(out[i - 1], out[static_cast<size_t>(rng.Uniform() * i)]);
  return out;
}

// Same partition up to a renaming of the clusters (noise and static labels must match as such).
::testing::AssertionResult SamePartition(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.size() != b.size()) return ::testing::AssertionFailure() << "sizes differ";
  std::map<int, int> ab, ba;
  for (size_t i = 0; i < a.size(); ++i) {
    if ((a[i] < 0 || b[i] < 0) && a[i] != b[i])
      return ::testing::AssertionFailure() << "vector " << i << ": " << a[i] << " vs " << b[i];
    if (a[i] < 0) continue;
    auto [it, new_a] = ab.emplace(a[i], b[i]);
    auto [jt, new_b] = ba.emplace(b[i], a[i]);
    if (it->second != b[i] || jt->second != a[i])
      return ::testing::AssertionFailure() << "vector " << i << " breaks the label bijection";
  }
  return ::testing::AssertionSuccess();
}

TEST(DbscanTest, GridEqualsBruteForceOnRandomFlow) {
  int border_total = 0, clusters_total = 0;
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    const auto flow = RandomFlow(seed, 12, 80, 150, 200, 8.0);
    for (double eps : {0.3, 0.5}) {
      for (int min_points : {3, 6, 12}) {
        DbscanConfig config;
        config.eps_distance_m = eps;
        config.min_points = min_points;
        const DbscanResult ref = DbscanBruteForce(flow, kDt, config);
        ASSERT_GT(ref.clusters.size(), 1u);
        ASSERT_GT(ref.static_count, 100);
        for (int threads : {1, 2, 3}) {
          config.threads = threads;
          const DbscanResult grid = Dbscan(flow, kDt, config);
          ASSERT_TRUE(SamePartition(grid.labels, ref.labels))
              << "seed " << seed << " eps " << eps << " min_points " << min_points;
          // Processing in index order makes the labels themselves equal, border ties included.
          ASSERT_EQ(grid.labels, ref.labels)
              << "seed " << seed << " eps " << eps << " min_points " << min_points;
          ASSERT_EQ(grid.clusters.size(), ref.clusters.size());
          for (size_t c = 0; c < ref.clusters.size(); ++c) {
            EXPECT_EQ(grid.clusters[c].core_count, ref.clusters[c].core_count);
            EXPECT_EQ(grid.clusters[c].members, ref.clusters[c].members);
          }
          EXPECT_EQ(grid.noise_count, ref.noise_count);
          EXPECT_EQ(grid.static_count, ref.static_count);
        }
        clusters_total += static_cast<int>(ref.clusters.size());
        for (const FlowCluster& c : ref.clusters)
          border_total += static_cast<int>(c.members.size()) - c.core_count;
      }
    }
  }
  // The comparison exercised border vectors, not only cores.
  EXPECT_GT(border_total, 100);
  EXPECT_GT(clusters_total, 50);
}

TEST(DbscanTest, BorderVectorGoesToTheClusterFoundFirst) {
  // Two clusters of 4 cores each, 1 m apart along x, moving alike; a vector halfway is within
  // eps (0.5 m) of one core of each but has only 3 neighbours (itself included): a border vector
  // of both. The sequential algorithm gives it to the cluster whose smallest index comes first.
  DbscanConfig config;
  config.eps_distance_m = 0.5;
  config.min_points = 4;
  std::vector<FlowVector> a, b;
  for (double x : {-0.3, -0.2, -0.1, 0.0}) a.push_back(Vec(x, 0, 1, 0));
  for (double x : {1.0, 1.1, 1.2, 1.3}) b.push_back(Vec(x, 0, 1, 0));
  const FlowVector middle = Vec(0.5, 0, 1, 0);

  std::vector<FlowVector> ab = a;  // a first
  ab.insert(ab.end(), b.begin(), b.end());
  ab.push_back(middle);
  std::vector<FlowVector> ba = b;  // b first
  ba.insert(ba.end(), a.begin(), a.end());
  ba.push_back(middle);
  for (const auto* flow : {&ab, &ba}) {
    for (const DbscanResult& r : {Dbscan(*flow, kDt, config), DbscanBruteForce(*flow, kDt, config)}) {
      ASSERT_EQ(r.clusters.size(), 2u);
      EXPECT_EQ(r.labels[8], 0);  // the first cluster, whichever group that is
      EXPECT_EQ(r.clusters[0].members.size(), 5u);
      EXPECT_EQ(r.clusters[0].core_count, 4);
      EXPECT_EQ(r.clusters[1].members.size(), 4u);
    }
  }
}

TEST(DbscanTest, ThresholdsStaticAndStatistics) {
  DbscanConfig config;
  config.eps_distance_m = 0.5;
  config.eps_heading_rad = 30 * M_PI / 180;
  config.eps_speed_mps = 0.4;
  config.min_points = 3;
  config.min_speed_mps = 0.2;
  std::vector<FlowVector> flow;
  // 0–3: walking west, headings straddling ±180° (2° apart across the wrap).
  for (int k = 0; k < 4; ++k) {
    const double h = (k % 2 ? 179.0 : -179.0) * M_PI / 180;
    flow.push_back(Vec(0.1 * k, 0, 1.2 * std::cos(h), 1.2 * std::sin(h)));
  }
  // 4–6: same place, walking east: another cluster (heading differs by ~180°).
  for (int k = 0; k < 3; ++k) flow.push_back(Vec(0.1 * k, 0.1, 1.2, 0));
  // 7–9: same place and heading as 4–6 but 0.6 m/s faster than them (> eps_speed).
  for (int k = 0; k < 3; ++k) flow.push_back(Vec(0.1 * k, 0.2, 1.8, 0));
  // 10–13: floor, 0.1 m/s of flow noise: static.
  for (int k = 0; k < 4; ++k) flow.push_back(Vec(0.1 * k, -0.1, 0.1, 0));
  // 14: alone, far away: noise.
  flow.push_back(Vec(5, 5, 1, 0));

  const DbscanResult r = Dbscan(flow, kDt, config);
  ASSERT_EQ(r.clusters.size(), 3u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r.labels[i], 0) << i;
  for (int i = 4; i < 7; ++i) EXPECT_EQ(r.labels[i], 1) << i;
  for (int i = 7; i < 10; ++i) EXPECT_EQ(r.labels[i], 2) << i;
  for (int i = 10; i < 14; ++i) EXPECT_EQ(r.labels[i], kStatic) << i;
  EXPECT_EQ(r.labels[14], kNoise);
  EXPECT_EQ(r.static_count, 4);
  EXPECT_EQ(r.noise_count, 1);
  // Mean velocity of the east walkers and centroid of their end points.
  EXPECT_NEAR(r.clusters[1].velocity_mps.x(), 1.2, 1e-12);
  EXPECT_NEAR(r.clusters[1].velocity_mps.y(), 0.0, 1e-12);
  EXPECT_NEAR(r.clusters[1].centroid_m.x(), 0.1 + 1.2 * kDt, 1e-12);
  EXPECT_NEAR(r.clusters[1].centroid_m.y(), 0.1, 1e-12);
  EXPECT_NEAR(r.clusters[0].velocity_mps.x(), -1.2 * std::cos(M_PI / 180), 1e-12);
  EXPECT_EQ(r.labels, DbscanBruteForce(flow, kDt, config).labels);
  EXPECT_NEAR(HeadingDifferenceRad(179 * M_PI / 180, -179 * M_PI / 180), 2 * M_PI / 180, 1e-12);
}

TEST(DbscanTest, TimingOnFiveThousandVectors) {
  // ~5000 vectors: 30 groups of 120 (Alg. 1 at step 8 gives 80 × 60 = 4800 per 640 × 480 frame)
  // plus noise and static floor, over a 10 m × 8 m view.
  const auto flow = RandomFlow(42, 30, 120, 400, 1000, 10.0);
  ASSERT_EQ(flow.size(), 5000u);
  DbscanConfig config;
  for (int threads : {1, 2}) {
    config.threads = threads;
    std::vector<double> ms;
    DbscanResult r;
    for (int rep = 0; rep < 100; ++rep) {
      Stopwatch sw;
      r = Dbscan(flow, kDt, config);
      ms.push_back(sw.ElapsedMs());
    }
    std::sort(ms.begin(), ms.end());
    std::printf("[ timing ] Dbscan, 5000 vectors, %d thread(s), 100 runs: min %.3f ms, median "
                "%.3f ms, p90 %.3f ms (%zu clusters, %d noise, %d static)\n",
                threads, ms[0], ms[ms.size() / 2], ms[ms.size() * 9 / 10], r.clusters.size(),
                r.noise_count, r.static_count);
  }
  Stopwatch sw;
  const DbscanResult ref = DbscanBruteForce(flow, kDt, config);
  std::printf("[ timing ] DbscanBruteForce, 5000 vectors: %.1f ms\n", sw.ElapsedMs());
  EXPECT_EQ(Dbscan(flow, kDt, config).labels, ref.labels);
}

TEST(DbscanTest, RejectsBadInput) {
  DbscanConfig config;
  EXPECT_THROW(Dbscan({Vec(0, 0, 1, 0)}, 0.0, config), Error);
  config.min_points = 0;
  EXPECT_THROW(Dbscan({Vec(0, 0, 1, 0)}, kDt, config), Error);
  config = {};
  std::vector<FlowVector> bad = {Vec(0, 0, 1, 0)};
  bad[0].q_m.x() = NAN;
  EXPECT_THROW(Dbscan(bad, kDt, config), Error);
  EXPECT_TRUE(Dbscan({}, kDt, config).labels.empty());
}

}  // namespace
}  // namespace crowdbench::perception::crowd_flow

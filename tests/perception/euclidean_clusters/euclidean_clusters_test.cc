#include "perception/euclidean_clusters/euclidean_clusters.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "common/rng.h"

namespace crowdbench::perception::euclidean_clusters {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr RandomBlobs(uint64_t seed, int n) {
  Rng rng(seed);
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (int i = 0; i < n; ++i) {
    // Points around a few centres, with chains that may or may not bridge them.
    const int c = static_cast<int>(rng.Uniform() * 5);
    cloud->push_back(pcl::PointXYZ(static_cast<float>(c * 0.4 + rng.Normal(0, 0.08)),
                                   static_cast<float>(rng.Normal(0, 0.08)),
                                   static_cast<float>(2.0 + rng.Normal(0, 0.08))));
  }
  return cloud;
}

TEST(GridEuclideanClustersTest, SamePartitionAsPclKdTree) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const auto cloud = RandomBlobs(seed, 3000);
    for (double tol : {0.02, 0.04, 0.06}) {
      const auto grid = GridEuclideanClusters(*cloud, tol);
      const auto tree = KdTreeEuclideanClusters(cloud, tol);
      ASSERT_GT(grid.size(), 1u);
      EXPECT_EQ(grid, tree) << "seed " << seed << " tolerance " << tol;
    }
  }
}

}  // namespace
}  // namespace crowdbench::perception::euclidean_clusters

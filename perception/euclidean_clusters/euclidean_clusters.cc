#include "perception/euclidean_clusters/euclidean_clusters.h"

#include <pcl/filters/voxel_grid.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <array>
#include <numeric>

#include "common/union_find.h"
#include "common/error.h"
#include "common/stopwatch.h"

namespace crowdbench::perception::euclidean_clusters {

namespace {

// Groups point indices by union–find root, ordered by each group's smallest index.
std::vector<std::vector<int>> Groups(UnionFind& uf, int n) {
  std::vector<int> slot(n, -1);
  std::vector<std::vector<int>> out;
  for (int i = 0; i < n; ++i) {
    const int r = uf.Find(i);
    if (slot[r] < 0) slot[r] = static_cast<int>(out.size()), out.emplace_back();
    out[slot[r]].push_back(i);
  }
  return out;
}

}  // namespace

std::vector<std::vector<int>> GridEuclideanClusters(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                                    double tolerance_m) {
  const int n = static_cast<int>(cloud.size());
  if (n == 0) return {};
  const float inv = static_cast<float>(1.0 / tolerance_m);
  const float tol2 = static_cast<float>(tolerance_m * tolerance_m);
  // Cell key: 21 bits per axis (±1e6 cells of 6 cm ≈ ±60 km: more than enough).
  auto key = [](int64_t x, int64_t y, int64_t z) {
    return ((x + (1 << 20)) << 42) | ((y + (1 << 20)) << 21) | (z + (1 << 20));
  };
  std::vector<std::pair<int64_t, int>> order(n);  // (cell key, point), sorted by cell
  for (int i = 0; i < n; ++i) {
    const auto& p = cloud.points[i];
    order[i] = {key(static_cast<int64_t>(std::floor(p.x * inv)),
                    static_cast<int64_t>(std::floor(p.y * inv)),
                    static_cast<int64_t>(std::floor(p.z * inv))),
                i};
  }
  std::sort(order.begin(), order.end());
  // Occupied cells: key and [begin, end) into `order`.
  struct Cell {
    int64_t key;
    int begin, end;
  };
  std::vector<Cell> cells;
  for (int i = 0; i < n; ++i) {
    if (cells.empty() || cells.back().key != order[i].first) cells.push_back({order[i].first, i, i});
    cells.back().end = i + 1;
  }
  auto find_cell = [&](int64_t k) -> const Cell* {
    auto it = std::lower_bound(cells.begin(), cells.end(), k,
                               [](const Cell& c, int64_t v) { return c.key < v; });
    return it != cells.end() && it->key == k ? &*it : nullptr;
  };
  constexpr int64_t kX = int64_t{1} << 42, kY = int64_t{1} << 21;
  UnionFind uf(n);
  for (const Cell& c : cells) {
    // Each pair of neighbouring cells once: this cell with itself and with the 13 neighbours
    // whose key is larger.
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const int64_t k = c.key + dx * kX + dy * kY + dz;
          if (k < c.key) continue;
          const Cell* o = k == c.key ? &c : find_cell(k);
          if (!o) continue;
          for (int a = c.begin; a < c.end; ++a) {
            const int i = order[a].second;
            const auto& p = cloud.points[i];
            for (int b = (o == &c ? a + 1 : o->begin); b < o->end; ++b) {
              const int j = order[b].second;
              const auto& q = cloud.points[j];
              const float ex = p.x - q.x, ey = p.y - q.y, ez = p.z - q.z;
              if (ex * ex + ey * ey + ez * ez <= tol2) uf.Join(i, j);
            }
          }
        }
  }
  return Groups(uf, n);
}

std::vector<std::vector<int>> KdTreeEuclideanClusters(
    const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, double tolerance_m) {
  if (cloud->empty()) return {};
  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(cloud);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(tolerance_m);
  ec.setMinClusterSize(1);
  ec.setMaxClusterSize(std::numeric_limits<int>::max());
  ec.setSearchMethod(tree);
  ec.setInputCloud(cloud);
  std::vector<pcl::PointIndices> found;
  ec.extract(found);
  // Same order as the grid variant: by smallest index, indices ascending.
  std::vector<std::vector<int>> out;
  for (auto& c : found) {
    std::sort(c.indices.begin(), c.indices.end());
    out.push_back(std::move(c.indices));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a[0] < b[0]; });
  return out;
}

namespace {
constexpr const char* kName = "euclidean_clusters";
constexpr std::array<std::pair<std::string_view, ClusterSearch>, 2> kClusterSearches{{
    {"grid", ClusterSearch::kGrid}, {"kdtree", ClusterSearch::kKdTree}}};
}  // namespace

void EuclideanClustersConfig::Serialize(config::Archive& a) {
  using config::Closed;
  using config::OpenClosed;
  a.Visit({"max_range_m", "points farther away are dropped"}, &max_range_m, OpenClosed(0, 20));
  a.Visit({"voxel_m", "voxel grid leaf (Sec. III-A)"}, &voxel_m, Closed(0.01, 0.5));
  a.Visit({"min_point_height_m", "points nearer the floor are dropped"}, &min_point_height_m,
          Closed(0, 3));
  a.Visit({"max_point_height_m", "points higher up are dropped"}, &max_point_height_m,
          OpenClosed(0, 5));
  a.Visit({"cluster_tolerance_m", "Euclidean clustering distance (Sec. III-C)"},
          &cluster_tolerance_m, OpenClosed(0, 1));
  a.Visit({"min_points", "smallest cluster that can be a person"}, &min_points,
          config::IntRange{1, 100000});
  a.Visit({"merge_distance_m", "clusters whose floor centroids are closer are merged"},
          &merge_distance_m, Closed(0, 2));
  a.Visit({"min_height_m", "lowest top of a person above the floor"}, &min_height_m, Closed(0, 3));
  a.Visit({"max_height_m", "highest top of a person"}, &max_height_m, OpenClosed(0, 3));
  a.Visit({"max_footprint_m", "widest footprint of a person"}, &max_footprint_m, OpenClosed(0, 5));
  config::VisitStruct(a, {"ground", "the RANSAC ground plane (Sec. III-B)"}, &ground);
  config::VisitEnum<ClusterSearch>(
      a, {"search", "neighbour search: a uniform grid, or the paper's KD-tree (same clusters)"},
      &search, kClusterSearches);
  a.CheckLess("min_point_height_m", min_point_height_m, "max_point_height_m", max_point_height_m);
  a.CheckLess("min_height_m", min_height_m, "max_height_m", max_height_m);
}

MethodInfo Info() {
  return Describe<EuclideanClusters, EuclideanClustersConfig>(
      kName, "person-sized Euclidean clusters above the floor (seed 002's front end)", {});
}

EuclideanClusters::EuclideanClusters(const EuclideanClustersConfig& c) : config_(c) {
  config::ValidateOrThrow(config_);
}

std::string EuclideanClusters::name() const { return kName; }

PerceptionOutput EuclideanClusters::Process(const render::SensorFrame& frame,
                                            const render::SensorFrame* /*previous*/) {
  PerceptionOutput out;
  Stopwatch sw;
  // 1. Valid points within range.
  auto valid = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  valid->reserve(frame.cloud->size() / 2);
  const float max_range = static_cast<float>(config_.max_range_m);
  for (const auto& p : frame.cloud->points) {
    if (std::isfinite(p.z) && p.z <= max_range) valid->push_back(pcl::PointXYZ(p.x, p.y, p.z));
  }
  // 2. Voxel grid (cropping by range keeps the voxel count far from int32 overflow).
  pcl::PointCloud<pcl::PointXYZ> down;
  pcl::VoxelGrid<pcl::PointXYZ> voxel;
  const float leaf = static_cast<float>(config_.voxel_m);
  voxel.setLeafSize(leaf, leaf, leaf);
  voxel.setInputCloud(valid);
  voxel.filter(down);
  out.stage_ms["voxel"] = sw.Lap();
  out.counts["points_valid"] = static_cast<int>(valid->size());
  out.counts["points_voxel"] = static_cast<int>(down.size());

  // 3. Ground plane.
  const Eigen::Vector3d up_C = ground_plane::UpInCamera(frame.X_WC);
  out.health.ground_plane = ground_plane::FitOrKeepGroundPlane(down, up_C, config_.ground, &last_plane_C_);
  out.stage_ms["ground"] = sw.Lap();
  if (!last_plane_C_) {
    out.health.why_nothing = "no ground plane found";
    return out;
  }
  const Eigen::Vector4d plane = *last_plane_C_;
  out.ground_C = plane;

  // 4. Points above the floor.
  auto above = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  std::vector<float> height;
  for (const auto& p : down.points) {
    const double h = plane.head<3>().dot(Eigen::Vector3d(p.x, p.y, p.z)) + plane[3];
    if (h > config_.min_point_height_m && h < config_.max_point_height_m) {
      above->push_back(p);
      height.push_back(static_cast<float>(h));
    }
  }
  // 5. Euclidean clusters.
  const std::vector<std::vector<int>> clusters =
      config_.search == ClusterSearch::kGrid
          ? GridEuclideanClusters(*above, config_.cluster_tolerance_m)
          : KdTreeEuclideanClusters(above, config_.cluster_tolerance_m);
  out.stage_ms["clusters"] = sw.Lap();
  out.counts["points_above_floor"] = static_cast<int>(above->size());
  out.counts["clusters"] = static_cast<int>(clusters.size());
  out.health.points_used = static_cast<int>(above->size());

  // 6. Merge clusters close on the floor (union–find over centroids).
  struct Blob {
    Eigen::Vector2d sum_W{0, 0};
    int n = 0;
    double top_m = 0;
    std::vector<int> points;
  };
  // Fragments of one or two voxels are sensor noise (mostly far floor points outside the band).
  std::vector<Blob> blobs;
  for (const std::vector<int>& cluster : clusters) {
    if (cluster.size() < 3) continue;
    blobs.emplace_back();
    Blob& blob = blobs.back();
    for (int idx : cluster) {
      const auto& p = above->points[idx];
      const Eigen::Vector3d p_W = frame.X_WC * Eigen::Vector3d(p.x, p.y, p.z);
      blob.sum_W += p_W.head<2>();
      blob.n++;
      blob.top_m = std::max(blob.top_m, static_cast<double>(height[idx]));
      blob.points.push_back(idx);
    }
  }
  UnionFind uf(static_cast<int>(blobs.size()));
  for (size_t i = 0; i < blobs.size(); ++i) {
    for (size_t j = i + 1; j < blobs.size(); ++j) {
      const Eigen::Vector2d ci = blobs[i].sum_W / blobs[i].n, cj = blobs[j].sum_W / blobs[j].n;
      if ((ci - cj).norm() < config_.merge_distance_m) uf.Join(i, j);
    }
  }
  std::vector<Blob> merged(blobs.size());
  for (size_t i = 0; i < blobs.size(); ++i) {
    Blob& m = merged[uf.Find(i)];
    m.sum_W += blobs[i].sum_W;
    m.n += blobs[i].n;
    m.top_m = std::max(m.top_m, blobs[i].top_m);
    m.points.insert(m.points.end(), blobs[i].points.begin(), blobs[i].points.end());
  }
  // 7. Person-sized blobs become detections.
  for (const Blob& b : merged) {
    if (b.n < config_.min_points) continue;
    if (b.top_m < config_.min_height_m || b.top_m > config_.max_height_m) continue;
    const Eigen::Vector2d c_W = b.sum_W / b.n;
    double radius = 0;
    for (int idx : b.points) {
      const auto& p = above->points[idx];
      radius = std::max(radius, ((frame.X_WC * Eigen::Vector3d(p.x, p.y, p.z)).head<2>() - c_W).norm());
    }
    if (2 * radius > config_.max_footprint_m) continue;
    Detection d;
    d.p_W = c_W;
    d.height_m = b.top_m;
    d.points = b.n;
    d.score = 1.0;
    out.detections.push_back(d);
  }
  out.stage_ms["detect"] = sw.Lap();
  if (out.detections.empty()) {
    out.health.why_nothing = above->empty() ? "no points above the floor"
                                            : "no cluster of a person's size and height";
  }
  return out;
}

}  // namespace crowdbench::perception::euclidean_clusters

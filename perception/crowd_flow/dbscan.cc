#include "perception/crowd_flow/dbscan.h"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstdint>
#include <numeric>

#include "common/union_find.h"
#include "common/error.h"
#include "common/parallel.h"

namespace crowdbench::perception::crowd_flow {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Per-vector features, structure of arrays (the grid pass reads them in cell order).
struct Features {
  std::vector<double> x, y, ux, uy, speed;  // position, unit heading, speed
  std::vector<Eigen::Vector2d> velocity;
  std::vector<char> moving;
};

struct Thresholds {
  double distance2, cos_heading, speed;
};

Features ComputeFeatures(const std::vector<FlowVector>& flow, double dt_s,
                         const DbscanConfig& config) {
  CB_CHECK(dt_s > 0 && std::isfinite(dt_s), "dbscan: dt_s must be > 0, got " << dt_s);
  config.Validate();
  const size_t n = flow.size();
  Features f;
  f.x.resize(n), f.y.resize(n), f.ux.resize(n), f.uy.resize(n), f.speed.resize(n);
  f.velocity.resize(n);
  f.moving.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const FlowVector& v = flow[i];
    CB_CHECK(v.p_m.allFinite() && v.q_m.allFinite(),
             "dbscan: flow[" << i << "] has a non-finite coordinate (replace invalid points "
                                "first, seed 000 Alg. 1)");
    const Eigen::Vector2d pos = config.distance_on_end_points ? v.q_m : v.p_m;
    // 1e8 m keeps every cell index inside int32 for any eps_distance_m ≥ 0.05 m.
    CB_CHECK(pos.cwiseAbs().maxCoeff() < 1e8, "dbscan: flow[" << i << "] is implausibly far");
    f.x[i] = pos.x(), f.y[i] = pos.y();
    f.velocity[i] = (v.q_m - v.p_m) / dt_s;
    f.speed[i] = f.velocity[i].norm();
    // Unit heading; a vector at rest gets heading 0, as atan2(0, 0) would give it.
    const Eigen::Vector2d u =
        f.speed[i] > 0 ? Eigen::Vector2d(f.velocity[i] / f.speed[i]) : Eigen::Vector2d::UnitX();
    f.ux[i] = u.x(), f.uy[i] = u.y();
    f.moving[i] = f.speed[i] >= config.min_speed_mps;
  }
  return f;
}

// The neighbour relation (Sec. 3.3). The heading test |Δθ| ≤ eps is done as cos Δθ ≥ cos eps
// (the same relation for eps in [0, π]) on unit vectors: no trigonometry and no angle wrap in the
// inner loop. Non-short-circuit '&': the three tests cost less than a mispredicted branch. The
// expression is symmetric bit for bit in (i, j), which the equality of the two implementations
// relies on.
inline bool Near(double xi, double yi, double ui, double vi, double si, double xj, double yj,
                 double uj, double vj, double sj, const Thresholds& t) {
  const double dx = xi - xj, dy = yi - yj;
  return (std::abs(si - sj) <= t.speed) & (dx * dx + dy * dy <= t.distance2) &
         (ui * uj + vi * vj >= t.cos_heading);
}

Thresholds MakeThresholds(const DbscanConfig& c) {
  return {c.eps_distance_m * c.eps_distance_m, std::cos(c.eps_heading_rad), c.eps_speed_mps};
}

// Clusters, counts and statistics from final labels and core flags (both by input index).
DbscanResult Finish(std::vector<int> labels, const std::vector<char>& core,
                    const std::vector<FlowVector>& flow, const Features& f, int cluster_count) {
  DbscanResult r;
  r.clusters.resize(cluster_count);
  for (size_t i = 0; i < labels.size(); ++i) {
    const int l = labels[i];
    if (l == kStatic) {
      ++r.static_count;
    } else if (l == kNoise) {
      ++r.noise_count;
    } else {
      FlowCluster& c = r.clusters[l];
      c.members.push_back(static_cast<int>(i));
      c.core_count += core[i] ? 1 : 0;
      c.centroid_m += flow[i].q_m;
      c.velocity_mps += f.velocity[i];
    }
  }
  for (FlowCluster& c : r.clusters) {
    const double k = static_cast<double>(c.members.size());
    c.centroid_m /= k;
    c.velocity_mps /= k;
  }
  r.labels = std::move(labels);
  return r;
}

}  // namespace

void DbscanConfig::Validate() const {
  CB_CHECK(eps_distance_m >= 0.05 && std::isfinite(eps_distance_m),
           "dbscan.eps_distance_m must be ≥ 0.05 m, got " << eps_distance_m);
  CB_CHECK(eps_heading_rad >= 0 && eps_heading_rad <= kPi,
           "dbscan.eps_heading_rad must be in [0, π], got " << eps_heading_rad);
  CB_CHECK(eps_speed_mps >= 0, "dbscan.eps_speed_mps must be ≥ 0, got " << eps_speed_mps);
  CB_CHECK(min_points >= 1, "dbscan.min_points must be ≥ 1, got " << min_points);
  CB_CHECK(min_speed_mps >= 0, "dbscan.min_speed_mps must be ≥ 0, got " << min_speed_mps);
  CB_CHECK(threads >= 1 && threads <= 256, "dbscan.threads must be in [1, 256], got " << threads);
}

double HeadingDifferenceRad(double a_rad, double b_rad) {
  double d = std::abs(a_rad - b_rad);
  d = std::fmod(d, 2 * kPi);
  return d > kPi ? 2 * kPi - d : d;
}

namespace {

// The grid pass of Dbscan in four steps: the moving vectors sorted into a uniform grid, then the
// three steps of the textbook algorithm over the pairs of neighbouring cells — (1) region queries
// and core flags, (2) cores chained into clusters, (3) border vectors attached.

struct Cell {
  uint64_t key;
  int begin, end;  // [begin, end) into the sorted vectors
};

// The moving vectors sorted by grid cell, their features copied in that order: the inner loop
// walks contiguous memory.
struct SortedGrid {
  std::vector<double> x, y, u, v, speed;
  std::vector<int> orig;   // sorted position → input index
  std::vector<Cell> cells;  // the occupied cells, by key
  // Per cell, the neighbouring cells whose key is larger (4 of the 8; -1 past the last): with
  // the cell itself, each neighbouring pair is tested once.
  std::vector<std::array<int, 4>> half_block;
  int size() const { return static_cast<int>(orig.size()); }
};

// Cells slightly larger than eps_distance_m, so that any two neighbours lie in the same or
// adjacent cells despite rounding in x / cell. Static vectors stay out.
SortedGrid SortIntoGrid(const Features& f, double eps_distance_m) {
  const int n = static_cast<int>(f.x.size());
  const double inv_cell = 1.0 / (eps_distance_m * (1.0 + 1e-9));
  auto key_of = [](int64_t cx, int64_t cy) {
    return (static_cast<uint64_t>(cx + (int64_t{1} << 31)) << 32) |
           static_cast<uint64_t>(cy + (int64_t{1} << 31));
  };
  std::vector<std::pair<uint64_t, int>> order;
  order.reserve(n);
  for (int i = 0; i < n; ++i) {
    if (!f.moving[i]) continue;
    order.emplace_back(key_of(static_cast<int64_t>(std::floor(f.x[i] * inv_cell)),
                              static_cast<int64_t>(std::floor(f.y[i] * inv_cell))),
                       i);
  }
  std::sort(order.begin(), order.end());
  const int m = static_cast<int>(order.size());
  SortedGrid g;
  g.x.resize(m), g.y.resize(m), g.u.resize(m), g.v.resize(m), g.speed.resize(m);
  g.orig.resize(m);
  for (int s = 0; s < m; ++s) {
    const int i = order[s].second;
    g.x[s] = f.x[i], g.y[s] = f.y[i], g.u[s] = f.ux[i], g.v[s] = f.uy[i], g.speed[s] = f.speed[i];
    g.orig[s] = i;
    if (g.cells.empty() || g.cells.back().key != order[s].first)
      g.cells.push_back({order[s].first, s, s});
    g.cells.back().end = s + 1;
  }
  return g;
}

void LinkHalfBlocks(SortedGrid* g) {
  const std::vector<Cell>& cells = g->cells;
  g->half_block.resize(cells.size());
  constexpr std::array<std::pair<int64_t, int64_t>, 4> kHalf = {{{0, 1}, {1, -1}, {1, 0}, {1, 1}}};
  for (size_t c = 0; c < cells.size(); ++c) {
    int k = 0;
    g->half_block[c].fill(-1);
    for (const auto& [dx, dy] : kHalf) {
      const uint64_t key = cells[c].key + static_cast<uint64_t>(dx * (int64_t{1} << 32) + dy);
      auto it = std::lower_bound(cells.begin() + c, cells.end(), key,
                                 [](const Cell& a, uint64_t v) { return a.key < v; });
      if (it != cells.end() && it->key == key)
        g->half_block[c][k++] = static_cast<int>(it - cells.begin());
    }
  }
}

struct ChunkState {
  std::vector<std::pair<int, int>> pairs;  // neighbouring (s, t), s ≠ t, sorted positions
  std::vector<int> count;                  // step 1: neighbours found per vector
  std::vector<int> best;                   // step 3: smallest cluster among core neighbours
  UnionFind uf{0};                         // step 2
};

// The work split: runs of cells holding about equal numbers of vectors, one per thread. Every
// step is a set operation over the pairs (counts, union, minimum), so the result does not depend
// on the split.
struct Chunks {
  Chunks(const SortedGrid& g, int threads) : count(ChunkCount(g.size(), threads)) {
    const int m = g.size(), n_cells = static_cast<int>(g.cells.size());
    first_cell.assign(count + 1, n_cells);
    first_cell[0] = 0;
    for (int k = 1, c = 0; k < count; ++k) {
      while (c < n_cells && g.cells[c].begin < static_cast<int64_t>(m) * k / count) ++c;
      first_cell[k] = c;
    }
    // Kept by the calling thread between calls: the pair buffers run to megabytes, and fresh
    // ones cost a page fault per 4 KiB on every frame (a third of the run time, measured).
    static thread_local std::vector<ChunkState> scratch;
    if (scratch.size() < static_cast<size_t>(count)) scratch.resize(count);
    state = &scratch;
    for (int k = 0; k < count; ++k) scratch[k].pairs.clear();
  }
  // fn(k, state of chunk k) for every chunk, the chunks on threads of their own.
  template <typename Fn>
  void Run(Fn&& fn) {
    ParallelChunks(count, count, [&](int, int b, int e) {
      for (int k = b; k < e; ++k) fn(k, (*state)[k]);
    }, 1);
  }
  ChunkState& operator[](int k) { return (*state)[k]; }

  int count;
  std::vector<int> first_cell;  // chunk k: cells [first_cell[k], first_cell[k + 1])
  std::vector<ChunkState>* state;
};

// 1. Region queries: the neighbouring pairs and the neighbour counts, hence the core flags
//    (≥ min_points neighbours, the vector itself included), by sorted position.
std::vector<char> FindCores(const SortedGrid& g, const Thresholds& th, int min_points,
                            Chunks& chunks) {
  const int m = g.size();
  chunks.Run([&](int k, ChunkState& st) {
    for (int c = chunks.first_cell[k]; c < chunks.first_cell[k + 1]; ++c) {
      for (int s = g.cells[c].begin; s < g.cells[c].end; ++s) {
        // Every candidate is written, the end advanced only past neighbours: no branch.
        auto test_range = [&](int b, int e) {
          size_t end = st.pairs.size();
          st.pairs.resize(end + (e - b));
          for (int t = b; t < e; ++t) {
            st.pairs[end] = {s, t};
            end += Near(g.x[s], g.y[s], g.u[s], g.v[s], g.speed[s], g.x[t], g.y[t], g.u[t],
                        g.v[t], g.speed[t], th);
          }
          st.pairs.resize(end);
        };
        test_range(s + 1, g.cells[c].end);
        for (int o : g.half_block[c]) {
          if (o < 0) break;
          test_range(g.cells[o].begin, g.cells[o].end);
        }
      }
    }
    st.count.assign(m, 0);
    for (const auto& [s, t] : st.pairs) ++st.count[s], ++st.count[t];
  });
  std::vector<char> core(m);
  for (int s = 0; s < m; ++s) {
    int count = 1;  // the vector itself
    for (int k = 0; k < chunks.count; ++k) count += chunks[k].count[s];
    core[s] = count >= min_points;
  }
  return core;
}

// 2. Core vectors chained by the relation: one union–find per chunk, folded together. Clusters
//    are numbered by their smallest core index, the order the sequential algorithm finds them.
//    @return the cluster count; `label` (by sorted position): the cores' clusters, kNoise else.
int ChainCores(const SortedGrid& g, const std::vector<char>& core, Chunks& chunks,
               std::vector<int>* label) {
  const int m = g.size();
  chunks.Run([&](int, ChunkState& st) {
    st.uf.parent.resize(m);
    std::iota(st.uf.parent.begin(), st.uf.parent.end(), 0);
    for (const auto& [s, t] : st.pairs)
      if (core[s] && core[t]) st.uf.Join(s, t);
  });
  UnionFind uf(m);
  for (int k = 0; k < chunks.count; ++k)
    for (int s = 0; s < m; ++s) uf.Join(s, chunks[k].uf.Find(s));
  std::vector<int> min_index(m, INT_MAX);
  for (int s = 0; s < m; ++s)
    if (core[s]) min_index[uf.Find(s)] = std::min(min_index[uf.Find(s)], g.orig[s]);
  std::vector<int> roots;
  for (int s = 0; s < m; ++s)
    if (core[s] && uf.Find(s) == s) roots.push_back(s);
  std::sort(roots.begin(), roots.end(),
            [&](int a, int b) { return min_index[a] < min_index[b]; });
  std::vector<int> cluster_of_root(m, -1);
  for (size_t k = 0; k < roots.size(); ++k) cluster_of_root[roots[k]] = static_cast<int>(k);
  label->assign(m, kNoise);
  for (int s = 0; s < m; ++s)
    if (core[s]) (*label)[s] = cluster_of_root[uf.Find(s)];
  return static_cast<int>(roots.size());
}

// 3. Border vectors: the cluster with the smallest number among their core neighbours (the
//    first cluster the sequential algorithm expands through them).
void AttachBorders(const std::vector<char>& core, Chunks& chunks, std::vector<int>* label) {
  const int m = static_cast<int>(core.size());
  const std::vector<int>& l = *label;
  chunks.Run([&](int, ChunkState& st) {
    st.best.assign(m, INT_MAX);
    for (const auto& [s, t] : st.pairs) {
      if (core[s] && !core[t]) st.best[t] = std::min(st.best[t], l[s]);
      if (core[t] && !core[s]) st.best[s] = std::min(st.best[s], l[t]);
    }
  });
  for (int s = 0; s < m; ++s) {
    if (core[s]) continue;
    int best = INT_MAX;
    for (int k = 0; k < chunks.count; ++k) best = std::min(best, chunks[k].best[s]);
    if (best != INT_MAX) (*label)[s] = best;
  }
}

}  // namespace

DbscanResult Dbscan(const std::vector<FlowVector>& flow, double dt_s, const DbscanConfig& config) {
  const Features f = ComputeFeatures(flow, dt_s, config);
  const Thresholds th = MakeThresholds(config);
  SortedGrid grid = SortIntoGrid(f, config.eps_distance_m);
  LinkHalfBlocks(&grid);
  Chunks chunks(grid, config.threads);
  const std::vector<char> core_s = FindCores(grid, th, config.min_points, chunks);  // step 1
  std::vector<int> label_s;
  const int cluster_count = ChainCores(grid, core_s, chunks, &label_s);          // step 2
  AttachBorders(core_s, chunks, &label_s);                                          // step 3
  // Back to input order; vectors left out of the grid are static.
  const int n = static_cast<int>(flow.size());
  std::vector<int> labels(n, kStatic);
  std::vector<char> core(n, 0);
  for (int s = 0; s < grid.size(); ++s)
    labels[grid.orig[s]] = label_s[s], core[grid.orig[s]] = core_s[s];
  return Finish(std::move(labels), core, flow, f, cluster_count);
}

DbscanResult DbscanBruteForce(const std::vector<FlowVector>& flow, double dt_s,
                              const DbscanConfig& config) {
  const Features f = ComputeFeatures(flow, dt_s, config);
  const Thresholds th = MakeThresholds(config);
  const int n = static_cast<int>(flow.size());
  constexpr int kUnvisited = INT_MIN;
  std::vector<int> labels(n, kUnvisited);
  std::vector<char> core(n, 0);
  auto region = [&](int i) {
    std::vector<int> out;
    for (int j = 0; j < n; ++j)
      if (f.moving[j] && Near(f.x[i], f.y[i], f.ux[i], f.uy[i], f.speed[i], f.x[j], f.y[j], f.ux[j],
                              f.uy[j], f.speed[j], th))
        out.push_back(j);
    return out;
  };
  for (int i = 0; i < n; ++i)
    if (!f.moving[i]) labels[i] = kStatic;
  int cluster = 0;
  for (int i = 0; i < n; ++i) {
    if (labels[i] != kUnvisited) continue;
    std::vector<int> seeds = region(i);
    if (static_cast<int>(seeds.size()) < config.min_points) {
      labels[i] = kNoise;  // may still become a border vector of a later cluster
      continue;
    }
    labels[i] = cluster;
    core[i] = 1;
    for (size_t k = 0; k < seeds.size(); ++k) {
      const int j = seeds[k];
      if (labels[j] == kNoise) labels[j] = cluster;  // border: its own query found too few
      if (labels[j] != kUnvisited) continue;
      labels[j] = cluster;
      std::vector<int> more = region(j);
      if (static_cast<int>(more.size()) >= config.min_points) {
        core[j] = 1;
        seeds.insert(seeds.end(), more.begin(), more.end());
      }
    }
    ++cluster;
  }
  return Finish(std::move(labels), core, flow, f, cluster);
}

}  // namespace crowdbench::perception::crowd_flow

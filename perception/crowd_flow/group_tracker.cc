#include "perception/crowd_flow/group_tracker.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_map>

#include "common/union_find.h"
#include "common/error.h"

namespace crowdbench::perception::crowd_flow {

namespace {

// Points of several groups in a hash grid of link-distance cells.
class PointGrid {
 public:
  PointGrid(double cell_m, const std::vector<std::vector<Eigen::Vector2d>>& groups)
      : inv_(1.0 / cell_m), points_(groups) {
    for (size_t g = 0; g < groups.size(); ++g)
      for (size_t i = 0; i < groups[g].size(); ++i)
        cells_[Key(groups[g][i])].push_back({static_cast<int>(g), static_cast<int>(i)});
  }
  /// Marks in `hit` every group with a point within r of p.
  void GroupsNear(const Eigen::Vector2d& p, double r, std::vector<char>* hit) const {
    const int64_t cx = Coord(p.x()), cy = Coord(p.y());
    for (int64_t dx = -1; dx <= 1; ++dx)
      for (int64_t dy = -1; dy <= 1; ++dy) {
        auto it = cells_.find(Pack(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (const auto& [g, i] : it->second)
          if (!(*hit)[g] && (points_[g][i] - p).squaredNorm() <= r * r) (*hit)[g] = 1;
      }
  }

 private:
  int64_t Coord(double v) const {
    return static_cast<int64_t>(std::floor(std::clamp(v * inv_, -1e9, 1e9)));
  }
  static int64_t Pack(int64_t x, int64_t y) { return (x << 32) ^ (y & 0xffffffff); }
  int64_t Key(const Eigen::Vector2d& p) const { return Pack(Coord(p.x()), Coord(p.y())); }
  double inv_;
  const std::vector<std::vector<Eigen::Vector2d>>& points_;
  std::unordered_map<int64_t, std::vector<std::pair<int, int>>> cells_;
};

// overlap[a][b]: fraction of group a's points within r of some point of group b.
std::vector<std::vector<double>> Overlap(const std::vector<std::vector<Eigen::Vector2d>>& from,
                                         const std::vector<std::vector<Eigen::Vector2d>>& to,
                                         double r) {
  // Cells a little larger than r: neighbours within r are in the 3 × 3 block despite rounding.
  const PointGrid grid(r * (1 + 1e-9), to);
  std::vector<std::vector<double>> out(from.size(), std::vector<double>(to.size(), 0.0));
  std::vector<char> hit(to.size());
  for (size_t a = 0; a < from.size(); ++a) {
    if (from[a].empty()) continue;
    for (const auto& p : from[a]) {
      std::fill(hit.begin(), hit.end(), 0);
      grid.GroupsNear(p, r, &hit);
      for (size_t b = 0; b < to.size(); ++b) out[a][b] += hit[b];
    }
    for (double& v : out[a]) v /= static_cast<double>(from[a].size());
  }
  return out;
}

}  // namespace

const char* ToString(GroupEventType type) {
  switch (type) {
    case GroupEventType::kBirth: return "birth";
    case GroupEventType::kDeath: return "death";
    case GroupEventType::kSplit: return "split";
    case GroupEventType::kMerge: return "merge";
    case GroupEventType::kRegroup: return "regroup";
  }
  return "?";
}

std::optional<perception::GroupChange> AsGroupChange(const GroupEvent& e) {
  using perception::GroupChangeType;
  if (e.type != GroupEventType::kSplit && e.type != GroupEventType::kMerge) return std::nullopt;
  return perception::GroupChange{
      e.type == GroupEventType::kSplit ? GroupChangeType::kSplit : GroupChangeType::kMerge, e.t_s,
      e.from_ids, e.to_ids};
}

void GroupTrackerConfig::Validate() const {
  CB_CHECK(link_distance_m > 0, "group_tracker.link_distance_m must be > 0, got "
                                    << link_distance_m);
  CB_CHECK(min_overlap > 0 && min_overlap <= 1,
           "group_tracker.min_overlap must be in (0, 1], got " << min_overlap);
  CB_CHECK(centroid_gate_m > 0, "group_tracker.centroid_gate_m must be > 0, got "
                                    << centroid_gate_m);
}

GroupTracker::GroupTracker(const GroupTrackerConfig& config) : config_(config) {
  config_.Validate();
}

GroupTrackerUpdate GroupTracker::Update(double t_s, const std::vector<GroupObservation>& groups) {
  CB_CHECK(std::isfinite(t_s) && (!t_prev_s_ || t_s > *t_prev_s_),
           "group_tracker: times must increase, got " << t_s << " after "
                                                      << (t_prev_s_ ? *t_prev_s_ : 0.0));
  const double dt = t_prev_s_ ? t_s - *t_prev_s_ : 0.0;
  const int np = static_cast<int>(prev_.size()), nc = static_cast<int>(groups.size());

  // Previous groups predicted to now; links by overlap (or centroids when points are missing).
  std::vector<std::vector<Eigen::Vector2d>> pred(np), cur(nc);
  for (int i = 0; i < np; ++i) {
    const Eigen::Vector2d shift = prev_[i].velocity_mps * dt;
    for (const auto& p : prev_[i].points_m) pred[i].push_back(p + shift);
  }
  for (int j = 0; j < nc; ++j) cur[j] = groups[j].points_m;
  const auto fwd = Overlap(pred, cur, config_.link_distance_m);  // [prev][cur]
  const auto bwd = Overlap(cur, pred, config_.link_distance_m);  // [cur][prev]
  UnionFind uf(np + nc);
  for (int i = 0; i < np; ++i)
    for (int j = 0; j < nc; ++j) {
      bool link;
      if (pred[i].empty() || cur[j].empty()) {
        const Eigen::Vector2d c = prev_[i].centroid_m + prev_[i].velocity_mps * dt;
        link = (c - groups[j].centroid_m).norm() <= config_.centroid_gate_m;
      } else {
        link = fwd[i][j] >= config_.min_overlap || bwd[j][i] >= config_.min_overlap;
      }
      if (link) uf.Join(i, np + j);
    }

  // Components: previous and current members, in index order.
  std::vector<std::vector<int>> comp_prev(np + nc), comp_cur(np + nc);
  for (int i = 0; i < np; ++i) comp_prev[uf.Find(i)].push_back(i);
  for (int j = 0; j < nc; ++j) comp_cur[uf.Find(np + j)].push_back(j);
  auto size_of = [](const GroupObservation& g) { return g.points_m.size(); };
  auto largest = [&](const std::vector<int>& idx, const std::vector<GroupObservation>& gs) {
    int best = idx[0];
    for (int k : idx)
      if (size_of(gs[k]) > size_of(gs[best])) best = k;
    return best;
  };

  GroupTrackerUpdate out;
  out.ids.assign(nc, -1);
  // Components in the order of their first current group, then those with none (deaths).
  std::vector<int> roots;
  for (int j = 0; j < nc; ++j)
    if (std::find(roots.begin(), roots.end(), uf.Find(np + j)) == roots.end())
      roots.push_back(uf.Find(np + j));
  for (int i = 0; i < np; ++i)
    if (comp_cur[uf.Find(i)].empty() &&
        std::find(roots.begin(), roots.end(), uf.Find(i)) == roots.end())
      roots.push_back(uf.Find(i));
  for (int root : roots) {
    const std::vector<int>& ps = comp_prev[root];
    const std::vector<int>& cs = comp_cur[root];
    GroupEvent ev;
    ev.t_s = t_s;
    for (int i : ps) ev.from_ids.push_back(prev_ids_[i]);
    std::sort(ev.from_ids.begin(), ev.from_ids.end());
    if (ps.empty()) {
      out.ids[cs[0]] = next_id_++;
      ev.type = GroupEventType::kBirth;
    } else if (cs.empty()) {
      ev.type = GroupEventType::kDeath;
    } else {
      const int heir = largest(cs, groups);
      out.ids[heir] = prev_ids_[largest(ps, prev_)];
      for (int j : cs)
        if (j != heir) out.ids[j] = next_id_++;
      if (ps.size() == 1 && cs.size() == 1) {
        continue;  // the group carries on: no event
      }
      ev.type = ps.size() == 1   ? GroupEventType::kSplit
                : cs.size() == 1 ? GroupEventType::kMerge
                                 : GroupEventType::kRegroup;
    }
    for (int j : cs) ev.to_ids.push_back(out.ids[j]);
    out.events.push_back(ev);
  }

  history_.insert(history_.end(), out.events.begin(), out.events.end());
  prev_ = groups;
  prev_ids_ = out.ids;
  t_prev_s_ = t_s;
  return out;
}

}  // namespace crowdbench::perception::crowd_flow

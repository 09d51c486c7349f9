#include "scoring/crowd_score.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "common/geometry.h"
#include "perception/crowd_flow/output.h"

namespace crowdbench::scoring {
namespace {

int Band(double visibility) {
  return std::clamp(static_cast<int>(visibility * kVisibilityBands), 0, kVisibilityBands - 1);
}

double Choose2(double n) { return n * (n - 1) / 2; }

}  // namespace

double AdjustedRandIndex(const std::vector<int>& a, const std::vector<int>& b) {
  const size_t n = a.size();
  if (n < 2 || b.size() != n) return std::numeric_limits<double>::quiet_NaN();
  std::map<std::pair<int, int>, int> joint;
  std::map<int, int> ra, rb;
  for (size_t i = 0; i < n; ++i) ++joint[{a[i], b[i]}], ++ra[a[i]], ++rb[b[i]];
  double index = 0, sa = 0, sb = 0;
  for (const auto& [k, c] : joint) index += Choose2(c);
  for (const auto& [k, c] : ra) sa += Choose2(c);
  for (const auto& [k, c] : rb) sb += Choose2(c);
  const double expected = sa * sb / Choose2(static_cast<double>(n));
  const double max_index = 0.5 * (sa + sb);
  // Both labellings all singletons or both one group: identical, and ARI's 0/0 is 1.
  if (max_index == expected) return 1.0;
  return (index - expected) / (max_index - expected);
}

double PearsonR(const std::vector<double>& x, const std::vector<double>& y) {
  const size_t n = x.size();
  if (n < 2 || y.size() != n) return std::numeric_limits<double>::quiet_NaN();
  double mx = 0, my = 0;
  for (size_t i = 0; i < n; ++i) mx += x[i], my += y[i];
  mx /= n, my /= n;
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (sxx == 0 || syy == 0) return std::numeric_limits<double>::quiet_NaN();
  return sxy / std::sqrt(sxx * syy);
}

namespace {

double IoU(const sim::BoxPx& t, const Eigen::Vector4i& b) {
  const int ix = std::min(t.x1, b[2]) - std::max(t.x0, b[0]) + 1;
  const int iy = std::min(t.y1, b[3]) - std::max(t.y0, b[1]) + 1;
  if (ix <= 0 || iy <= 0) return 0.0;
  const double inter = static_cast<double>(ix) * iy;
  const double uni = static_cast<double>(t.x1 - t.x0 + 1) * (t.y1 - t.y0 + 1) +
                     static_cast<double>(b[2] - b[0] + 1) * (b[3] - b[1] + 1) - inter;
  return inter / uni;
}

/// Which agents a box detection matches, IoU ≥ 0.5, one to one, greedily by IoU. `amodal`: the
/// amodal box clipped to the w × h image (the visible box where silhouettes were not computed);
/// else the box of the visible pixels.
std::vector<bool> BoxHits(const sim::TruthFrame& truth, const perception::PerceptionOutput& out,
                          bool amodal, int w, int h) {
  const int n = static_cast<int>(truth.agents.size());
  struct Pair { double iou; int agent, det; };
  std::vector<Pair> pairs;
  for (int a = 0; a < n; ++a) {
    const sim::AgentTruth& agent = truth.agents[a];
    if (!agent.active || agent.box.empty()) continue;
    sim::BoxPx t = agent.box;
    if (amodal && !agent.amodal_box.empty()) {
      t = agent.amodal_box;
      t.x0 = std::max(t.x0, 0), t.y0 = std::max(t.y0, 0);
      t.x1 = std::min(t.x1, w - 1), t.y1 = std::min(t.y1, h - 1);
    }
    for (size_t d = 0; d < out.detections.size(); ++d) {
      if (!out.detections[d].box_px) continue;
      const double iou = IoU(t, *out.detections[d].box_px);
      if (iou >= 0.5) pairs.push_back({iou, a, static_cast<int>(d)});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) {
    return x.iou != y.iou ? x.iou > y.iou : x.det != y.det ? x.det < y.det : x.agent < y.agent;
  });
  std::vector<bool> hit(n, false), used(out.detections.size(), false);
  for (const Pair& p : pairs)
    if (!hit[p.agent] && !used[p.det]) hit[p.agent] = used[p.det] = true;
  return hit;
}

}  // namespace

CrowdFrameScore ScoreCrowdFrame(const sim::TruthFrame& truth, const cv::Mat& agent_index,
                                const perception::PerceptionOutput& out,
                                const CrowdScoringConfig& config) {
  CrowdFrameScore s;
  s.frame = truth.index;
  const int n = static_cast<int>(truth.agents.size());
  // crowd_flow's own output: its flow vectors and group regions (none for other methods).
  const auto* own = out.Extension<perception::crowd_flow::CrowdFlowOutput>();
  const std::vector<perception::crowd_flow::FlowSample> no_flow;
  const std::vector<perception::crowd_flow::GroupRegion> no_regions;
  const auto& flow = own ? own->flow : no_flow;
  const auto& regions = own ? own->regions : no_regions;
  // Which group's vectors land on which agent: votes per (agent, group).
  // A vector counts for an agent when it ends on the agent's pixels and its floor end point lies
  // on the agent's footprint: a vector of the group in front that ends on an edge pixel of
  // someone behind does not detect them.
  std::vector<std::map<int, int>> votes(n);
  const double r2 = config.person_radius_m * config.person_radius_m;
  for (const perception::crowd_flow::FlowSample& f : flow) {
    if (f.group < 0) continue;
    const int u = static_cast<int>(std::lround(f.end_px.x()));
    const int v = static_cast<int>(std::lround(f.end_px.y()));
    if (u < 0 || v < 0 || u >= agent_index.cols || v >= agent_index.rows) continue;
    const int a = agent_index.at<int32_t>(v, u);
    if (a >= 0 && a < n && (f.end_W - truth.agents[a].p_W).squaredNorm() <= r2)
      ++votes[a][f.group];
  }
  // Box detectors (no flow): a person is detected when a box matches theirs, IoU ≥ 0.5, one to
  // one (the PASCAL VOC criterion), against the amodal box clipped to the image (what an
  // annotator draws for a partly hidden person: docs/crowd_flow.md); the match against the box
  // of the visible pixels alone is kept beside it.
  const bool boxes = own == nullptr;  // crowd_flow always carries its extension, flow or not
  const std::vector<bool> box_hit = boxes ? BoxHits(truth, out, true, agent_index.cols, agent_index.rows)
                                          : std::vector<bool>(n, false);
  const std::vector<bool> visible_box_hit =
      boxes ? BoxHits(truth, out, false, agent_index.cols, agent_index.rows) : std::vector<bool>(n, false);
  std::vector<int> method_label, truth_label;
  for (int a = 0; a < n; ++a) {
    const sim::AgentTruth& t = truth.agents[a];
    if (!t.active) continue;
    // Silhouettes computed: in view when any of it falls inside the image, in the population
    // when enough of it is seen. Not computed (visibility -1): the visible pixels decide, and
    // nobody is known to be hidden.
    const bool silhouettes = t.visibility >= 0;
    if (!silhouettes) s.visibility_computed = false;
    if (t.centroid_depth_m <= 0 || t.centroid_depth_m > config.range_m) continue;
    bool seen = false;
    if (silhouettes) {
      if (t.unoccluded_px <= 0) continue;  // out of view
      seen = t.visibility >= config.min_visible_share;
    } else {
      seen = t.visible_px >= config.min_visible_px;
      if (!seen) continue;
    }
    const bool detected = !votes[a].empty() || box_hit[a];
    bool covered = detected;
    for (size_t g = 0; g < regions.size() && !covered; ++g)
      if (regions[g].polygon_W.size() >= 3 && PointInPolygon(regions[g].polygon_W, t.p_W))
        covered = true;
    auto add = [&](GroupCounts& c) {
      c.people += t.persons;
      if (detected) c.detected += t.persons;
      if (covered) c.covered += t.persons;
    };
    if (seen && boxes) {
      s.visible_boxes.people += t.persons;
      if (visible_box_hit[a]) s.visible_boxes.detected += t.persons, s.visible_boxes.covered += t.persons;
    }
    if (!seen) {
      add(s.hidden);
      if (t.moving) add(s.hidden_moving);
      continue;
    }
    add(s.all);
    if (t.moving) add(s.moving);
    if (silhouettes) {
      const int band = Band(t.visibility);
      s.band_people[band] += t.persons;
      if (detected) s.band_detected[band] += t.persons;
      if (covered) s.band_covered[band] += t.persons;
    }
    if (!votes[a].empty()) {
      // The agent's group in the method: the one most of its vectors belong to.
      const auto best = std::max_element(votes[a].begin(), votes[a].end(),
                                         [](auto& x, auto& y) { return x.second < y.second; });
      method_label.push_back(best->first);
      truth_label.push_back(t.group_id >= 0 ? t.group_id : -1 - a);  // alone: its own group
    }
  }
  s.ari_agents = static_cast<int>(method_label.size());
  s.ari = AdjustedRandIndex(method_label, truth_label);

  // Polygon area and the part of it that holds nobody, on a grid over the polygons' bounds.
  Eigen::Vector2d lo(1e18, 1e18), hi(-1e18, -1e18);
  for (const auto& r : regions)
    for (const auto& p : r.polygon_W) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  if (lo.x() < hi.x()) {
    const double cell = config.coverage_cell_m;
    for (double y = lo.y() + 0.5 * cell; y < hi.y(); y += cell)
      for (double x = lo.x() + 0.5 * cell; x < hi.x(); x += cell) {
        const Eigen::Vector2d p(x, y);
        bool inside = false;
        for (const auto& r : regions)
          if (r.polygon_W.size() >= 3 && PointInPolygon(r.polygon_W, p)) {
            inside = true;
            break;
          }
        if (!inside) continue;
        s.polygon_area_m2 += cell * cell;
        bool someone = false;
        for (const sim::AgentTruth& t : truth.agents)
          if (t.active && (t.p_W - p).squaredNorm() <= r2) {
            someone = true;
            break;
          }
        if (!someone) s.empty_area_m2 += cell * cell;
      }
  }
  return s;
}

std::vector<perception::GroupChange> TrueGroupChanges(
    const std::vector<crowds::GroupEvent>& events) {
  std::vector<perception::GroupChange> out;
  for (const crowds::GroupEvent& e : events)
    out.push_back({e.type == crowds::GroupEvent::Type::kSplit ? perception::GroupChangeType::kSplit
                                                              : perception::GroupChangeType::kMerge,
                   e.time_s, e.from_groups, e.into_groups});
  return out;
}

ChangeScore ScoreChanges(const std::vector<perception::GroupChange>& truth,
                         const std::vector<perception::GroupChange>& reported, double window_s) {
  ChangeScore c;
  c.truth = static_cast<int>(truth.size());
  c.reported = static_cast<int>(reported.size());
  auto near = [&](const perception::GroupChange& e,
                  const std::vector<perception::GroupChange>& others) {
    for (const perception::GroupChange& o : others)
      if (o.type == e.type && std::abs(o.t_s - e.t_s) <= window_s) return true;
    return false;
  };
  for (const perception::GroupChange& e : truth) c.truth_found += near(e, reported);
  for (const perception::GroupChange& e : reported) c.reported_true += near(e, truth);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  c.recall = c.truth ? static_cast<double>(c.truth_found) / c.truth : nan;
  c.precision = c.reported ? static_cast<double>(c.reported_true) / c.reported : nan;
  return c;
}

namespace {

// Sums one population over the frames; the per-frame shares averaged over the frames holding
// someone of it, the pooled ones from the sums.
GroupShares Shares(const std::vector<CrowdFrameScore>& frames, GroupCounts CrowdFrameScore::*which) {
  GroupShares g;
  double detected = 0, covered = 0;
  for (const CrowdFrameScore& f : frames) {
    const GroupCounts& c = f.*which;
    g.people += c.people, g.detected += c.detected, g.covered += c.covered;
    if (c.people <= 0) continue;
    ++g.frames;
    detected += static_cast<double>(c.detected) / c.people;
    covered += static_cast<double>(c.covered) / c.people;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  g.detected_share = g.frames ? detected / g.frames : nan;
  g.covered_share = g.frames ? covered / g.frames : nan;
  g.detected_share_pooled = g.people ? static_cast<double>(g.detected) / g.people : nan;
  g.covered_share_pooled = g.people ? static_cast<double>(g.covered) / g.people : nan;
  return g;
}

}  // namespace

CrowdSummary SummariseCrowd(const std::vector<CrowdFrameScore>& frames,
                            const CrowdScoringConfig& config) {
  CrowdSummary u;
  u.frames = static_cast<int>(frames.size());
  u.all = Shares(frames, &CrowdFrameScore::all);
  u.moving = Shares(frames, &CrowdFrameScore::moving);
  u.hidden = Shares(frames, &CrowdFrameScore::hidden);
  u.hidden_moving = Shares(frames, &CrowdFrameScore::hidden_moving);
  u.visible_boxes = Shares(frames, &CrowdFrameScore::visible_boxes);
  std::vector<double> truth, covered, detected;
  double polygon = 0, empty = 0, ari = 0;
  for (const CrowdFrameScore& f : frames) {
    truth.push_back(f.all.people), covered.push_back(f.all.covered), detected.push_back(f.all.detected);
    u.visibility_computed = u.visibility_computed && f.visibility_computed;
    for (int b = 0; b < kVisibilityBands; ++b) {
      u.band_people[b] += f.band_people[b];
      u.band_detected_share[b] += f.band_detected[b];
      u.band_covered_share[b] += f.band_covered[b];
    }
    polygon += f.polygon_area_m2, empty += f.empty_area_m2;
    if (!std::isnan(f.ari)) ari += f.ari, ++u.ari_frames;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int b = 0; b < kVisibilityBands; ++b) {
    u.band_detected_share[b] = u.band_people[b] ? u.band_detected_share[b] / u.band_people[b] : nan;
    u.band_covered_share[b] = u.band_people[b] ? u.band_covered_share[b] / u.band_people[b] : nan;
  }
  if (!u.visibility_computed) {
    // Some frames had no silhouettes: who was hidden is unknown there, and the bands are
    // partial. Refuse them rather than report part of a run as the whole.
    const double refused = nan;
    for (GroupShares* g : {&u.hidden, &u.hidden_moving})
      g->detected_share = g->covered_share = g->detected_share_pooled = g->covered_share_pooled =
          refused;
    u.band_detected_share.fill(nan), u.band_covered_share.fill(nan);
    u.visibility_note = "ground_truth.visibility is off: population = people in range with >= " +
                        std::to_string(config.min_visible_px) +
                        " visible px; hidden people and visibility bands not scored";
  }
  u.covered_vs_truth_r = PearsonR(covered, truth);
  u.detected_vs_truth_r = PearsonR(detected, truth);
  u.false_coverage = polygon > 0 ? empty / polygon : 0.0;
  u.mean_ari = u.ari_frames ? ari / u.ari_frames : nan;
  return u;
}

}  // namespace crowdbench::scoring

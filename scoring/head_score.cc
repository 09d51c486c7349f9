#include "scoring/head_score.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <unordered_map>

#include "common/format.h"
#include "scoring/detection_ap.h"

namespace crowdbench::scoring {
namespace {

/// Detection indices by descending score, ties in input order; NaN as −∞ (a strict weak order).
std::vector<int> ScoreOrder(const std::vector<HeadDetection>& detections) {
  const auto key = [&](int i) {
    const double s = detections[i].score;
    return std::isnan(s) ? -std::numeric_limits<double>::infinity() : s;
  };
  std::vector<int> order(detections.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key(a) > key(b); });
  return order;
}

/// Sec. IV's EER on a HeadCurve's points (see HeadEer: the n-th point, exactly).
HeadEer EqualErrorRate(const std::vector<HeadCurvePoint>& points, int labels) {
  if (labels <= 0) return {std::nullopt, "no heads to find"};
  if (static_cast<int>(points.size()) < labels)
    return {std::nullopt, Format("precision stays above recall: %d counted detections for %d heads",
                                 static_cast<int>(points.size()), labels)};
  const HeadCurvePoint& p = points[labels - 1];
  return {HeadEerPoint{p.recall, p.score, labels}, ""};
}

/// The curve of the heads `in_group` accepts: TPs on them and every FP; detections on other
/// heads and ignored ones are no points.
template <typename InGroup>
HeadCurve CurveOf(const std::vector<HeadDetection>& detections, const std::vector<int>& order,
                  const std::vector<HeadMatch>& matches, const std::vector<HeadLabel>& labels,
                  InGroup in_group) {
  HeadCurve c;
  for (const HeadLabel& l : labels) c.labels += !l.ignore && in_group(l) ? 1 : 0;
  for (int i : order) {
    const HeadMatch& m = matches[i];
    if (m.outcome == HeadOutcome::kIgnored) {
      ++c.ignored;
      continue;
    }
    if (m.outcome == HeadOutcome::kTruePositive) {
      if (!in_group(labels[m.label])) continue;
      ++c.true_positives;
    } else {
      ++c.false_positives;
    }
    const int kept = c.true_positives + c.false_positives;
    c.points.push_back({detections[i].score, c.labels > 0 ? double(c.true_positives) / c.labels : 0.0,
                        double(c.true_positives) / kept});
  }
  if (c.labels > 0) {
    std::vector<double> recall, precision;
    for (const HeadCurvePoint& p : c.points) recall.push_back(p.recall), precision.push_back(p.precision);
    c.ap = VocAllPointAp(recall, precision);  // detection_ap.h: VOC's all-point form
  }
  c.eer = EqualErrorRate(c.points, c.labels);
  return c;
}

/// TPs on the group's heads among the first `kept` counted detections (the overall EER's cut).
template <typename InGroup>
int TruePositivesInFirst(int kept, const std::vector<int>& order, const std::vector<HeadMatch>& matches,
                         const std::vector<HeadLabel>& labels, InGroup in_group) {
  int counted = 0, tp = 0;
  for (int i : order) {
    if (counted == kept) break;
    const HeadMatch& m = matches[i];
    if (m.outcome == HeadOutcome::kIgnored) continue;
    ++counted;
    if (m.outcome == HeadOutcome::kTruePositive && in_group(labels[m.label])) ++tp;
  }
  return tp;
}

struct Scored {
  const std::vector<HeadDetection>& detections;
  const std::vector<HeadLabel>& labels;
  std::vector<int> order;
  std::vector<HeadMatch> matches;
  HeadEer overall_eer;
};

/// One group as ScoreHeads' comment says: other groups' heads left out, every FP kept.
template <typename InGroup>
HeadGroupScore GroupScore(const Scored& s, std::string name, InGroup in_group) {
  const HeadCurve c = CurveOf(s.detections, s.order, s.matches, s.labels, in_group);
  HeadGroupScore g{std::move(name), c.labels, c.true_positives, std::nullopt, std::nullopt, c.ap, c.eer};
  if (c.labels == 0) return g;
  g.recall = double(c.true_positives) / c.labels;
  if (s.overall_eer.point)
    g.recall_at_eer =
        double(TruePositivesInFirst(s.overall_eer.point->detections_kept, s.order, s.matches, s.labels, in_group)) /
        c.labels;
  return g;
}

/// "lo-hi unit", the last band "lo+ unit", or "lo-top unit" when the value cannot exceed `top`.
std::string BandName(const std::vector<double>& edges, size_t band, const char* unit,
                     std::optional<double> top = std::nullopt) {
  if (band + 1 < edges.size()) return Format("%g-%g%s", edges[band], edges[band + 1], unit);
  return top ? Format("%g-%g%s", edges[band], *top, unit) : Format("%g+%s", edges[band], unit);
}

/// One group per band [e_i, e_i+1), the last open above; a value below e0 or NaN is in none.
template <typename Value>
std::vector<HeadGroupScore> BandScores(const Scored& s, const std::vector<double>& edges, const char* unit,
                                       Value value, std::optional<double> top = std::nullopt) {
  std::vector<HeadGroupScore> bands;
  for (size_t b = 0; b < edges.size(); ++b) {
    const double lo = edges[b];
    const double hi = b + 1 < edges.size() ? edges[b + 1] : std::numeric_limits<double>::infinity();
    bands.push_back(GroupScore(s, BandName(edges, b, unit, top), [&](const HeadLabel& l) {
      const double v = value(l);
      return v >= lo && v < hi;
    }));
  }
  return bands;
}

nlohmann::json Num(std::optional<double> v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

nlohmann::json EerJson(const HeadEer& e) {
  if (!e.point) return nullptr;
  return {{"rate", e.point->rate}, {"score_threshold", e.point->score_threshold},
          {"detections_kept", e.point->detections_kept}};
}

nlohmann::json GroupsJson(const std::vector<HeadGroupScore>& groups, const char* key) {
  nlohmann::json rows = nlohmann::json::array();
  for (const HeadGroupScore& g : groups)
    rows.push_back({{key, g.name}, {"heads", g.labels}, {"tp", g.true_positives}, {"recall", Num(g.recall)},
                    {"recall_at_eer", Num(g.recall_at_eer)}, {"ap", Num(g.ap)}, {"eer", EerJson(g.eer)},
                    {"eer_note", g.eer.why_none.empty() ? nlohmann::json(nullptr) : nlohmann::json(g.eer.why_none)}});
  return rows;
}

}  // namespace

double HeadDistanceTo(const HeadDetection& d, const Eigen::Vector3d& head_W, HeadDistance distance) {
  if (distance == HeadDistance::kBox && d.box_W) return d.box_W->DistanceTo(head_W);
  return (d.head_W - head_W).norm();
}

void HeadScoreConfig::Serialize(config::Archive& a) {
  a.Visit({"match_radius_m", "seed 002: farthest a head detection may lie from a true head (Sec. IV: 0.15 m)"},
          &match_radius_m, config::OpenClosed(0, 1));
  config::VisitEnum<HeadDistance>(
      a, {"distance", "what the radius is measured from: centre (the head estimate) or box (the detected head's box, the paper's words)"},
      &distance, kHeadDistanceNames);
}

std::vector<HeadMatch> MatchHeads(const std::vector<HeadDetection>& detections,
                                  const std::vector<HeadLabel>& labels, double radius_m, HeadDistance distance) {
  std::unordered_map<int, std::vector<int>> labels_of_frame;
  for (size_t j = 0; j < labels.size(); ++j) labels_of_frame[labels[j].frame].push_back(static_cast<int>(j));
  std::vector<HeadMatch> matches(detections.size());
  std::vector<bool> taken(labels.size(), false);
  for (int i : ScoreOrder(detections)) {
    const auto it = labels_of_frame.find(detections[i].frame);
    if (it == labels_of_frame.end()) continue;  // a FP: no head in its frame
    double best_m = std::numeric_limits<double>::infinity();
    int best = -1;
    for (int j : it->second) {
      if (taken[j]) continue;  // used up; ignored heads never are
      const double d_m = HeadDistanceTo(detections[i], labels[j].head_W, distance);
      if (d_m < best_m) best_m = d_m, best = j;
    }
    // Sec. IV: "not apart more than 0.15 m" — the radius itself still matches.
    if (best < 0 || !(best_m <= radius_m)) continue;
    if (labels[best].ignore) {
      matches[i] = {HeadOutcome::kIgnored, best, best_m};
    } else {
      taken[best] = true;
      matches[i] = {HeadOutcome::kTruePositive, best, best_m};
    }
  }
  return matches;
}

HeadScore ScoreHeads(const std::vector<HeadDetection>& detections, const std::vector<HeadLabel>& labels,
                     const HeadScoreConfig& config) {
  Scored s{detections, labels, ScoreOrder(detections), MatchHeads(detections, labels, config.match_radius_m, config.distance), {}};
  HeadScore r;
  r.match_radius_m = config.match_radius_m;
  r.distance = config.distance;
  for (const HeadLabel& l : labels) r.ignored_labels += l.ignore ? 1 : 0;
  r.all = CurveOf(detections, s.order, s.matches, labels, [](const HeadLabel&) { return true; });
  s.overall_eer = r.all.eer;
  std::map<std::string, int> poses;
  for (const HeadLabel& l : labels)
    if (!l.ignore) ++poses[l.pose];
  for (const auto& [pose, count] : poses)
    r.by_pose.push_back(GroupScore(s, pose, [&pose](const HeadLabel& l) { return l.pose == pose; }));
  r.by_distance = BandScores(s, config.distance_edges_m, " m", [](const HeadLabel& l) { return l.distance_m; });
  r.by_visibility =
      BandScores(s, config.visibility_edges, "", [](const HeadLabel& l) { return l.visibility; }, 1.0);
  r.by_density =
      BandScores(s, config.density_edges_ppm2, " p/m2", [](const HeadLabel& l) { return l.density_ppm2; });
  return r;
}

std::vector<HeadLabel> HeadLabelsOf(int frame, const std::vector<sim::AgentTruth>& agents,
                                    const Eigen::Vector3d& sensor_W, const ScoringConfig& counted,
                                    double density_radius_m) {
  std::vector<Eigen::Vector2d> feet_W;
  for (const sim::AgentTruth& a : agents)
    if (a.active)
      for (const sim::PersonTruth& p : a.people) feet_W.push_back(p.feet_W);
  const double disc_m2 = std::numbers::pi * density_radius_m * density_radius_m;
  std::vector<HeadLabel> heads;
  for (const sim::AgentTruth& a : agents) {
    if (!a.active) continue;
    for (const sim::PersonTruth& p : a.people) {
      const auto near = std::count_if(feet_W.begin(), feet_W.end(), [&](const Eigen::Vector2d& f) {
        return (f - p.feet_W).norm() <= density_radius_m;
      });
      heads.push_back({frame, p.head_W, p.pose, (p.head_W - sensor_W).norm(), a.visibility,
                       double(near) / disc_m2, AgentRequirement(a, counted) < 2});
    }
  }
  return heads;
}

std::vector<HeadDetection> HeadDetectionsOf(int frame, const std::vector<perception::Detection>& detections) {
  std::vector<HeadDetection> heads;
  for (const perception::Detection& d : detections)
    if (d.head_W) heads.push_back({frame, *d.head_W, d.score, d.head_box_W});
  return heads;
}

nlohmann::json HeadScoreJson(const HeadScore& score, int curve_points) {
  using nlohmann::json;
  const HeadCurve& c = score.all;
  json curve = json::array();
  const int n = static_cast<int>(c.points.size());
  const int shown = std::min(std::max(curve_points, 0), n);
  for (int k = 0; k < shown; ++k) {
    // Evenly spaced indices ending on the last point.
    const HeadCurvePoint& p = c.points[shown == 1 ? n - 1 : (long(n - 1) * k) / (shown - 1)];
    curve.push_back({{"score", p.score}, {"recall", p.recall}, {"precision", p.precision}});
  }
  const int kept = c.true_positives + c.false_positives;
  return {{"match_radius_m", score.match_radius_m},
          {"distance", std::string(config::NameOf(kHeadDistanceNames, score.distance))},
          {"heads", c.labels},
          {"ignored_heads", score.ignored_labels},
          {"tp", c.true_positives},
          {"fp", c.false_positives},
          {"ignored_detections", c.ignored},
          {"recall", c.labels > 0 ? json(double(c.true_positives) / c.labels) : json(nullptr)},
          {"precision", kept > 0 ? json(double(c.true_positives) / kept) : json(nullptr)},
          {"ap", Num(c.ap)},
          {"eer", EerJson(c.eer)},
          {"eer_note", c.eer.why_none.empty() ? json(nullptr) : json(c.eer.why_none)},
          {"by_pose", GroupsJson(score.by_pose, "pose")},
          {"by_distance", GroupsJson(score.by_distance, "distance")},
          {"by_visibility", GroupsJson(score.by_visibility, "visibility")},
          {"by_density", GroupsJson(score.by_density, "density")},
          {"curve", curve}};
}

}  // namespace crowdbench::scoring

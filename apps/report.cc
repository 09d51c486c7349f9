#include "apps/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "common/format.h"
#include "common/stats.h"
#include "perception/crowd_flow/output.h"

namespace crowdbench::apps {
namespace {

}  // namespace

SensorShare SensorCostShare(const RunResult& run) {
  // Medians of the per-frame sums, so one slow frame of one stage does not skew the ratio.
  SensorShare s;
  auto stage = [&](const char* name) -> const std::vector<double>* {
    auto it = run.stage_ms.find(name);
    return it == run.stage_ms.end() ? nullptr : &it->second;
  };
  const auto *rgb = stage("render_rgb"), *depth = stage("depth"), *seg = stage("segmentation");
  const auto *sd = stage("sensor_depth"), *sc = stage("sensor_color"), *proj = stage("projector");
  if (!rgb || !depth || !seg || !sd || !sc || rgb->empty()) return s;
  std::vector<double> render, sensor;
  for (size_t i = 0; i < rgb->size(); ++i) {
    render.push_back((*rgb)[i] + (*depth)[i] + (*seg)[i]);
    sensor.push_back((*sd)[i] + (*sc)[i]);
  }
  s.render_ms = Median(render);
  s.sensor_ms = Median(sensor);
  s.projector_ms = proj ? Median(*proj) : 0.0;
  return s;
}

StageStats StatsOf(const std::vector<double>& ms) {
  StageStats s;
  if (ms.empty()) return s;
  double sum = 0;
  for (double x : ms) sum += x;
  s.mean_ms = sum / ms.size();
  s.median_ms = Median(ms);
  s.p90_ms = Percentile(ms, 0.9);
  return s;
}

namespace {

using json = nlohmann::json;

// A density region over the steady part of the run: once the controller's slow trim (τ = 30 s,
// crowds/crowd.cc) has had its time since the crowd started, the warm-up included. Held: the
// time-averaged density within ±10 % of the target's.
constexpr double kDensitySettle_s = 30.0;
constexpr double kDensityTolerance = 0.10;

struct DensityHold {
  double from_s = 0.0;
  int frames = 0;
  double mean_ppm2 = 0.0, sd_ppm2 = 0.0, target_ppm2 = 0.0;
  crowds::DensityHoldStats stats;

  bool Held() const {
    return frames > 0 && std::abs(mean_ppm2 - target_ppm2) <= kDensityTolerance * target_ppm2 + 1e-9;
  }
  /// Why not, from what held the controller up ("" when held).
  std::string Why() const {
    if (Held()) return "";
    if (frames == 0) return "no frame in the steady part";
    if (mean_ppm2 > target_ppm2)
      return "above its target: more people walk through it than it releases (flows it does not "
             "feed, or people slowed inside it)";
    const double n = std::max<double>(1.0, static_cast<double>(stats.substeps));
    const double no_body = stats.no_body / n, no_room = stats.no_room / n, full = stats.queues_full / n;
    if (no_body >= std::max(no_room, full) && no_body > 0.05)
      return Format("the fed flows' %d bodies were all in use in %.0f%% of sub-steps (pool too "
                    "small: raise the flows' capacity)", stats.pool_bodies, 100 * no_body);
    if (no_room >= full && no_room > 0.05)
      return Format("the next party found no free floor at its source in %.0f%% of sub-steps "
                    "(source too small or crowded)", 100 * no_room);
    if (full > 0.05)
      return Format("every fed flow had its most parties waiting in %.0f%% of sub-steps (sources "
                    "too slow)", 100 * full);
    return "the people released did not reach it in time (route blocked or long)";
  }
};

DensityHold HoldOf(const RunResult& run, size_t d) {
  DensityHold h;
  h.from_s = std::max(0.0, kDensitySettle_s - run.scenario.world.crowd.warmup_s);
  if (d < run.density_stats.size()) h.stats = run.density_stats[d];
  std::vector<double> v;
  double target = 0.0;
  for (const sim::TruthFrame& f : run.truth) {
    if (f.t_s + 1e-9 < h.from_s || d >= f.density_ppm2.size()) continue;
    v.push_back(f.density_ppm2[d]);
    target += f.density_target_ppm2[d];
  }
  h.frames = static_cast<int>(v.size());
  if (v.empty()) return h;
  double sum = 0.0, sq = 0.0;
  for (double x : v) sum += x;
  h.mean_ppm2 = sum / v.size();
  for (double x : v) sq += (x - h.mean_ppm2) * (x - h.mean_ppm2);
  h.sd_ppm2 = std::sqrt(sq / v.size());
  h.target_ppm2 = target / v.size();
  return h;
}

// The crowd the sensor faced: who was there, in groups or not, how dense, and whether any two
// bodies overlapped.
json CrowdJson(const RunResult& run) {
  std::map<std::string, std::set<int>> ids_by_kind;
  std::set<int> ids, grouped;
  int max_active = 0, frames_with_overlap = 0, max_pairs = 0;
  double max_overlap = 0.0, persons_sum = 0.0;
  for (const sim::TruthFrame& f : run.truth) {
    int active = 0;
    for (const sim::AgentTruth& a : f.agents) {
      if (!a.active) continue;
      ++active;
      persons_sum += a.persons;
      ids.insert(a.id);
      ids_by_kind[a.kind].insert(a.id);
      if (a.group_id >= 0) grouped.insert(a.id);
    }
    max_active = std::max(max_active, active);
    max_pairs = std::max(max_pairs, f.overlapping_pairs);
    frames_with_overlap += f.overlapping_pairs > 0;
    max_overlap = std::max(max_overlap, f.max_overlap_m);
  }
  json kinds = json::object();
  for (const auto& [kind, set] : ids_by_kind) kinds[kind] = set.size();
  json events = json::array();
  for (const crowds::GroupEvent& e : run.group_events)
    events.push_back({{"t_s", e.time_s},
                      {"type", crowds::GroupEventName(e.type)},
                      {"from_groups", e.from_groups},
                      {"into_groups", e.into_groups},
                      {"agent_ids", e.agent_ids}});
  json density = json::array();
  for (size_t d = 0; d < run.scenario.world.crowd.density.size(); ++d) {
    std::vector<double> v, target;
    for (const sim::TruthFrame& f : run.truth)
      if (d < f.density_ppm2.size()) v.push_back(f.density_ppm2[d]), target.push_back(f.density_target_ppm2[d]);
    if (v.empty()) continue;
    double sum = 0, tsum = 0;
    for (double x : v) sum += x;
    for (double x : target) tsum += x;
    const DensityHold hold = HoldOf(run, d);
    density.push_back({{"region", run.scenario.world.crowd.density[d].region.name},
                       {"mean_target_ppm2", tsum / target.size()},
                       {"mean_ppm2", sum / v.size()},
                       {"median_ppm2", Median(v)},
                       {"min_ppm2", *std::min_element(v.begin(), v.end())},
                       {"max_ppm2", *std::max_element(v.begin(), v.end())},
                       {"steady_from_s", hold.from_s},
                       {"steady_frames", hold.frames},
                       {"steady_mean_ppm2", hold.frames ? json(hold.mean_ppm2) : json(nullptr)},
                       {"steady_sd_ppm2", hold.frames ? json(hold.sd_ppm2) : json(nullptr)},
                       {"steady_target_ppm2", hold.frames ? json(hold.target_ppm2) : json(nullptr)},
                       {"held", hold.Held()},
                       {"why_not_held", hold.Why()}});
  }
  return {{"agents_seen", ids.size()},
          {"density", density},
          {"agents_by_kind", kinds},
          {"share_in_groups", ids.empty() ? 0.0 : double(grouped.size()) / ids.size()},
          {"max_agents_at_once", max_active},
          {"mean_persons_per_frame", run.truth.empty() ? 0.0 : persons_sum / run.truth.size()},
          {"footprint_overlap",
           {{"frames_with_overlap", frames_with_overlap},
            {"max_pairs", max_pairs},
            {"max_depth_m", max_overlap}}},
          {"group_events", events}};
}

}  // namespace

std::string MethodHealth::MostCommonReason() const {
  std::string best;
  int most = 0;
  for (const auto& [why, n] : why_nothing)
    if (n > most) best = why, most = n;
  return best;
}

MethodHealth HealthOf(const MethodRun& m, const RunResult& run) {
  MethodHealth h;
  for (size_t f = 0; f < m.outputs.size(); ++f) {
    const perception::PerceptionOutput& out = m.outputs[f];
    ++h.frames;
    if (out.detections.empty() && out.groups.empty()) {
      ++h.frames_with_nothing;
      ++h.why_nothing[out.health.why_nothing.empty() ? "no reason given" : out.health.why_nothing];
    }
    if (out.health.ground_plane) h.ground_plane_frames = std::max(h.ground_plane_frames, 0) + *out.health.ground_plane;
    const scoring::FrameScore& s = m.scores[f];
    h.required += s.agents_required;
    h.optional += s.agents_optional;
    for (const sim::AgentTruth& a : run.truth[f].agents) {
      if (!a.active) continue;
      h.in_view += a.visible_px > 0;
      h.hidden += a.visible_px <= 0 && a.unoccluded_px > 0;
    }
  }
  return h;
}

std::string HealthWarnings(const RunResult& run) {
  std::string o;
  for (size_t d = 0; d < run.scenario.world.crowd.density.size(); ++d) {
    const DensityHold h = HoldOf(run, d);
    if (h.Held()) continue;
    const std::string& name = run.scenario.world.crowd.density[d].region.name;
    if (h.frames == 0) {
      o += Format("warning: density region %s: no frame after its %.0f s settling time, so whether "
                  "it holds its target is not known (run longer or warm up: crowd.warmup_s)\n",
                  name.c_str(), h.from_s);
    } else {
      o += Format("warning: density region %s held %.2f ± %.2f persons/m² against %.2f (%+.0f%%) "
                  "from t = %.0f s: %s\n",
                  name.c_str(), h.mean_ppm2, h.sd_ppm2, h.target_ppm2,
                  100.0 * (h.mean_ppm2 / h.target_ppm2 - 1.0), h.from_s, h.Why().c_str());
    }
  }
  for (const MethodRun& m : run.methods) {
    const MethodHealth h = HealthOf(m, run);
    if (h.frames > 0 && 2 * h.frames_with_nothing > h.frames) {
      o += Format("warning: %s gave nothing in %d of %d frames (most often: %s)", m.name.c_str(),
                  h.frames_with_nothing, h.frames, h.MostCommonReason().c_str());
      if (h.ground_plane_frames >= 0)
        o += Format("; ground plane found in %d frames", h.ground_plane_frames);
      o += "\n";
    }
    // The people a method is held to: a small share of those in view means the figures speak
    // for few of them (barely visible, or without valid depth: dark clothes, far away).
    if (h.in_view >= 10 && h.required < 0.3 * h.in_view) {
      o += Format("warning: %s was held to %ld of %ld agent-frames in view (%.0f%%); the rest were "
                  "barely visible or without valid depth\n",
                  m.name.c_str(), h.required, h.in_view, 100.0 * h.required / h.in_view);
    }
  }
  return o;
}

std::string HealthCsv(const RunResult& run) {
  std::ostringstream o;
  o << "frame,method,detections,groups,ground_plane,points_used,why_nothing\n";
  for (const MethodRun& m : run.methods) {
    for (size_t f = 0; f < m.outputs.size(); ++f) {
      const perception::PerceptionOutput& out = m.outputs[f];
      const std::string plane = !out.health.ground_plane ? "" : *out.health.ground_plane ? "1" : "0";
      o << Format("%d,%s,%zu,%zu,%s,%d,%s\n", m.scores[f].frame, m.name.c_str(), out.detections.size(),
                  out.groups.size(), plane.c_str(), out.health.points_used, out.health.why_nothing.c_str());
    }
  }
  return o.str();
}

RobotRun RobotRunOf(const RunResult& run) {
  RobotRun r;
  for (const sim::TruthFrame& f : run.truth) {
    const sim::RobotTruth& t = f.robot;
    const double position = (t.odometry_W.p_m - t.pose_W.p_m).norm();
    const double heading = std::abs(robot::WrapAngle_rad(t.odometry_W.theta_rad - t.pose_W.theta_rad));
    r.max_position_error_m = std::max(r.max_position_error_m, position);
    r.max_heading_error_deg = std::max(r.max_heading_error_deg, heading * 180.0 / M_PI);
    r.final_position_error_m = position;
    r.final_heading_error_deg = heading * 180.0 / M_PI;
    r.distance_m = t.odometer_m;
    r.frames_blocked += t.blocked;
    if (t.clearance_m < r.min_clearance_m) {
      r.min_clearance_m = t.clearance_m;
      r.min_clearance_frame = f.index;
      r.min_clearance_agent_id = t.nearest_agent_id;
    }
  }
  return r;
}

std::string RobotCsv(const RunResult& run) {
  std::ostringstream o;
  o << "frame,t_s,x_m,y_m,heading_rad,odometry_x_m,odometry_y_m,odometry_heading_rad,speed_mps,"
       "odometer_m,blocked,clearance_m,nearest_agent_id\n";
  for (const sim::TruthFrame& f : run.truth) {
    const sim::RobotTruth& t = f.robot;
    o << Format("%d,%.4f,%.5f,%.5f,%.6f,%.5f,%.5f,%.6f,%.4f,%.4f,%d,%.4f,%d\n", f.index, f.t_s,
                t.pose_W.p_m.x(), t.pose_W.p_m.y(), t.pose_W.theta_rad, t.odometry_W.p_m.x(),
                t.odometry_W.p_m.y(), t.odometry_W.theta_rad, t.speed_mps, t.odometer_m,
                t.blocked ? 1 : 0, t.clearance_m > 1e8 ? -1.0 : t.clearance_m, t.nearest_agent_id);
  }
  return o.str();
}

namespace {

nlohmann::json Num(double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); }

/// A method's stages (seed 001's Fig. 9 and 10): precision and recall of any class and
/// class-aware, the class check and the depth error of the matches.
nlohmann::// Seed 002's head scores: the configured reading, with the other one's figures when it was scored.
json HeadsJson(const MethodRun& m) {
  json j = scoring::HeadScoreJson(m.head_score, 50);
  if (m.head_score_other) {
    const scoring::HeadScore& o = *m.head_score_other;
    const scoring::HeadCurve& c = o.all;
    j["other_reading"] = {{"distance", std::string(config::NameOf(scoring::kHeadDistanceNames, o.distance))},
                          {"tp", c.true_positives}, {"fp", c.false_positives},
                          {"ap", c.ap ? json(*c.ap) : json(nullptr)},
                          {"eer_rate", c.eer.point ? json(c.eer.point->rate) : json(nullptr)}};
  }
  return j;
}

json StagesJson(const MethodRun& m) {
  if (m.stages.empty()) return nullptr;
  nlohmann::json stages = nlohmann::json::array();
  for (const StageRun& s : m.stages) {
    const scoring::Summary &any = s.any_class_summary, &same = s.same_class_summary;
    stages.push_back(
        {{"name", s.name},
         {"any_class", {{"tp", any.tp}, {"fp", any.fp}, {"fn", any.fn}, {"recall", Num(any.recall)},
                        {"precision", Num(any.precision)}}},
         {"same_class", {{"tp", same.tp}, {"fp", same.fp}, {"fn", same.fn}, {"recall", Num(same.recall)},
                         {"precision", Num(same.precision)}}},
         {"class_accuracy", Num(s.ClassAccuracy())},
         {"matches_checked", s.class_checked},
         {"class_confusion", s.class_confusion},
         {"depth_abs_error_m", Num(s.DepthAbsError_m())}});
  }
  return stages;
}

nlohmann::json MotJson(const scoring::MotCounts& c) {
  return {{"truth", c.truth}, {"tp", c.tp}, {"fp", c.fp}, {"fn", c.fn}, {"idsw", c.idsw},
          {"mota", Num(c.Mota())}, {"motp_m", Num(c.Motp_m())}, {"recall", Num(c.Recall())},
          {"precision", Num(c.Precision())}, {"class_accuracy", Num(c.ClassAccuracy())}};
}

/// The person a guiding or following robot is with (seed 001's Sec. 5) and the method's counts
/// on them; none when the robot is with nobody.
std::optional<std::pair<int, scoring::MotCounts>> GuidedCounts(const MethodRun& m, const robot::RobotConfig& robot) {
  const bool with_person = robot.motion == robot::Motion::kGuide || robot.motion == robot::Motion::kFollow;
  if (!with_person || !robot.agent) return std::nullopt;
  const auto it = m.clear_mot.by_object.find(*robot.agent);
  return std::pair{*robot.agent, it == m.clear_mot.by_object.end() ? scoring::MotCounts{} : it->second};
}

/// How often the method had a track on the guided person, under how many ids, with which class.
nlohmann::json GuidedJson(const MethodRun& m, const robot::RobotConfig& robot) {
  const auto guided = GuidedCounts(m, robot);
  if (!guided) return nullptr;
  const scoring::MotCounts& c = guided->second;
  return {{"agent_id", guided->first}, {"frames_required", c.truth}, {"frames_tracked", c.tp},
          {"tracked_share", Num(c.Recall())}, {"id_switches", c.idsw},
          {"class_accuracy", Num(c.ClassAccuracy())}};
}

/// CLEAR-MOT and HOTA of a method that reports track ids, overall and by bin.
nlohmann::json TrackingJson(const MethodRun& m, double radius_m, const robot::RobotConfig& robot) {
  if (!m.tracked) return nullptr;
  const scoring::ClearMotResult& c = m.clear_mot;
  auto bins = [](const std::map<int, scoring::MotCounts>& by, const char* key, auto name) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& [bin, counts] : by) {
      nlohmann::json row = MotJson(counts);
      row[key] = name(bin);
      rows.push_back(row);
    }
    return rows;
  };
  const scoring::HotaResult& h = m.hota;
  return {{"radius_m", radius_m},
          {"clear_mot", MotJson(c.all)},
          {"tracks", {{"truth", c.truth_tracks}, {"reported", c.hypothesis_tracks},
                      {"mostly_tracked", c.mostly_tracked}, {"partially_tracked", c.partially_tracked},
                      {"mostly_lost", c.mostly_lost}}},
          {"hota", {{"hota", Num(h.hota)}, {"deta", Num(h.deta)}, {"assa", Num(h.assa)}, {"loca", Num(h.loca)},
                    {"alpha", h.alpha}, {"hota_at", h.hota_at}, {"deta_at", h.deta_at}, {"assa_at", h.assa_at}}},
          {"by_distance", bins(c.by_distance, "distance", scoring::DistanceBinName)},
          {"by_visibility", bins(c.by_visibility, "visibility", scoring::VisibilityBandName)},
          {"by_agents_in_view", bins(c.by_crowd, "agents_in_view", scoring::CrowdBandName)},
          {"guided_person", GuidedJson(m, robot)}};
}

}  // namespace

std::string ReportJson(const RunResult& run) {
  using nlohmann::json;
  const Scenario& s = run.scenario;
  json j;
  j["scenario"] = {{"name", s.name},          {"source", s.source},
                   {"seed", s.seed},          {"frames", run.frames},
                   {"frame_rate_hz", s.frame_rate_hz},
                   {"agents", s.world.agents.size()}};
  const auto K = render::Intrinsics::FromFovy(s.world.camera.fovy_deg, run.width_px, run.height_px);
  j["sensor"] = {{"model", render::DepthModelName(s.sensor.model)},
                 {"width_px", run.width_px},
                 {"height_px", run.height_px},
                 {"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx}, {"cy", K.cy},
                 {"invalid_fraction", run.invalid_fraction}};
  // The intrinsics above are the image's: the colour camera's when the depth is registered.
  if (const render::RegistrationConfig* reg = s.sensor.Registration()) {
    const auto ir = render::Intrinsics::FromFovy(reg->ir_fovy_deg, reg->ir_width_px, reg->ir_height_px);
    j["sensor"]["registered"] = {{"color_offset_m", reg->color_offset_m},
                                 {"ir_width_px", ir.width}, {"ir_height_px", ir.height},
                                 {"ir_fx", ir.fx}, {"ir_fy", ir.fy}, {"ir_cx", ir.cx}, {"ir_cy", ir.cy}};
  }
  j["scoring"] = {{"match_radius_m", s.scoring.match_radius_m},
                  {"tracking_radius_m", s.scoring.tracking_radius_m},
                  {"require_valid_depth", s.scoring.require_valid_depth},
                  {"min_visibility", s.scoring.min_visibility},
                  {"min_visible_px", s.scoring.min_visible_px},
                  {"heads", {{"match_radius_m", s.head_scoring.match_radius_m},
                             {"distance", std::string(config::NameOf(scoring::kHeadDistanceNames, s.head_scoring.distance))}}}};
  json methods = json::array();
  for (const MethodRun& m : run.methods) {
    const scoring::Summary& u = m.summary;
    json crowd = nullptr;
    if (m.groups) {
      const scoring::CrowdSummary& c = m.crowd_summary;
      json bands = json::array();
      for (int b = 0; b < scoring::kVisibilityBands; ++b)
        bands.push_back({{"visibility", Format("%d-%d%%", 25 * b, 25 * (b + 1))},
                         {"people", c.band_people[b]},
                         {"detected_share", Num(c.band_detected_share[b])},
                         {"covered_share", Num(c.band_covered_share[b])}});
      auto shares = [](const scoring::GroupShares& g) {
        return json{{"people_frames", g.people}, {"frames", g.frames},
                    {"detected_share", Num(g.detected_share)},
                    {"covered_share", Num(g.covered_share)},
                    {"detected_share_pooled", Num(g.detected_share_pooled)},
                    {"covered_share_pooled", Num(g.covered_share_pooled)}};
      };
      const scoring::CrowdScoringConfig& gs = run.scenario.group_scoring;
      json hidden = nullptr, hidden_moving = nullptr;
      if (c.visibility_computed) hidden = shares(c.hidden), hidden_moving = shares(c.hidden_moving);
      crowd = {{"people_frames", c.all.people},
               {"detected_share", Num(c.all.detected_share)},
               {"covered_share", Num(c.all.covered_share)},
               {"detected_share_pooled", Num(c.all.detected_share_pooled)},
               {"covered_share_pooled", Num(c.all.covered_share_pooled)},
               {"all", shares(c.all)},
               {"moving", shares(c.moving)},
               {"hidden", hidden},
               {"hidden_moving", hidden_moving},
               {"visible_boxes", c.visible_boxes.people > 0 ? shares(c.visible_boxes) : json(nullptr)},
               {"population",
                {{"visibility_computed", c.visibility_computed},
                 {"rule", c.visibility_computed
                              ? Format("visibility >= %g", gs.min_visible_share)
                              : Format("visible_px >= %d", gs.min_visible_px)},
                 {"note", c.visibility_note.empty() ? json(nullptr) : json(c.visibility_note)},
                 {"detected_end_radius_m", gs.person_radius_m}}},
               {"covered_vs_truth_r", Num(c.covered_vs_truth_r)},
               {"detected_vs_truth_r", Num(c.detected_vs_truth_r)},
               {"by_visibility", bands}, {"false_coverage", c.false_coverage},
               {"mean_ari", Num(c.mean_ari)}, {"ari_frames", c.ari_frames},
               {"splits_and_merges",
                {{"truth", c.changes.truth}, {"reported", c.changes.reported},
                 {"precision", Num(c.changes.precision)}, {"recall", Num(c.changes.recall)},
                 {"window_s", 1.0}}}};
    }
    const MethodHealth h = HealthOf(m, run);
    json reasons = json::object();
    for (const auto& [why, n] : h.why_nothing) reasons[why] = n;
    const json health = {{"frames_with_nothing", h.frames_with_nothing},
                         {"why_nothing", reasons},
                         {"ground_plane_frames", h.ground_plane_frames >= 0 ? json(h.ground_plane_frames) : json(nullptr)},
                         {"agent_frames",
                          {{"in_view", h.in_view}, {"required", h.required},
                           {"optional", h.optional}, {"hidden", h.hidden}}}};
    methods.push_back({{"name", m.name},
                       {"health", health},
                       {"groups", crowd},
                       {"frames", u.frames},
                       {"tp", u.tp}, {"fp", u.fp}, {"fn", u.fn}, {"ignored", u.ignored},
                       {"recall", u.recall}, {"precision", u.precision}, {"f1", u.f1},
                       {"stages", StagesJson(m)},
                       {"tracking", TrackingJson(m, s.scoring.tracking_radius_m, s.world.robot)},
                       {"heads", m.heads ? HeadsJson(m) : json(nullptr)},
                       {"position_error_m",
                        {{"mean", u.mean_error_m}, {"median", u.median_error_m},
                         {"rmse", u.rmse_m}, {"p95", u.p95_error_m}}}});
  }
  j["methods"] = methods;
  // Visibility of the agents over all frames (how hard the scene was).
  int seen = 0, hidden = 0;
  double vis_sum = 0;
  for (const auto& f : run.truth)
    for (const auto& a : f.agents) {
      if (a.visible_px > 0) ++seen, vis_sum += a.visibility;
      else if (a.unoccluded_px > 0) ++hidden;
    }
  j["ground_truth"] = {{"agent_frames_seen", seen},
                       {"agent_frames_in_view_but_hidden", hidden},
                       {"mean_visibility_when_seen", seen ? vis_sum / seen : 0.0}};
  j["crowd"] = CrowdJson(run);
  const RobotRun robot = RobotRunOf(run);
  const robot::RobotConfig& rc = s.world.robot;
  const bool anyone = robot.min_clearance_m < 1e8;
  j["robot"] = {{"motion", std::string(config::NameOf(robot::kMotionNames, rc.motion))},
                {"footprint", std::string(config::NameOf(robot::kShapeNames, rc.footprint.shape))},
                {"distance_m", robot.distance_m},
                {"frames_blocked", robot.frames_blocked},
                {"min_clearance_m", anyone ? json(robot.min_clearance_m) : json(nullptr)},
                {"min_clearance_frame", robot.min_clearance_frame},
                {"min_clearance_agent_id", robot.min_clearance_agent_id},
                {"odometry",
                 {{"noise", rc.odometry.Enabled()},
                  {"final_position_error_m", robot.final_position_error_m},
                  {"max_position_error_m", robot.max_position_error_m},
                  {"final_heading_error_deg", robot.final_heading_error_deg},
                  {"max_heading_error_deg", robot.max_heading_error_deg}}}};
  json timing = json::object();
  for (const std::string& stage : run.stage_order) {
    auto it = run.stage_ms.find(stage);
    if (it == run.stage_ms.end()) continue;
    const StageStats st = StatsOf(it->second);
    timing[stage] = {{"median_ms", st.median_ms}, {"mean_ms", st.mean_ms}, {"p90_ms", st.p90_ms}};
  }
  // The whole frame: per frame the sum of the stages timed in every frame (a suite's speed floor).
  std::vector<double> total_ms(static_cast<size_t>(std::max(run.frames, 0)), 0.0);
  for (const auto& [stage, ms] : run.stage_ms)
    if (ms.size() == total_ms.size())
      for (size_t f = 0; f < ms.size(); ++f) total_ms[f] += ms[f];
  if (!total_ms.empty()) {
    const StageStats st = StatsOf(total_ms);
    timing["total"] = {{"median_ms", st.median_ms}, {"mean_ms", st.mean_ms}, {"p90_ms", st.p90_ms}};
  }
  double passes = 0;
  for (int p : run.visibility_passes) passes += p;
  const SensorShare share = SensorCostShare(run);
  j["timing"] = {{"per_frame_ms", timing},
                 {"visibility_passes_per_frame",
                  run.visibility_passes.empty() ? 0.0 : passes / run.visibility_passes.size()},
                 {"frames", run.frames},
                 {"sensor_share_of_render",
                  {{"sensor_ms", share.sensor_ms}, {"render_ms", share.render_ms},
                   {"projector_ms", share.projector_ms},
                   {"ratio", share.render_ms > 0 ? share.sensor_ms / share.render_ms : 0.0}}},
                 {"wall_s", run.wall_s},
                 {"hardware_threads", std::thread::hardware_concurrency()},
                 {"gl_renderer", run.gl_renderer}};
  return j.dump(2) + "\n";
}

std::string FramesCsv(const RunResult& run) {
  std::ostringstream o;
  o << "frame,t_s,method,agents_total,agents_required,agents_optional,detections,tp,fp,fn,"
       "ignored,mean_error_m\n";
  for (const MethodRun& m : run.methods)
    for (const scoring::FrameScore& f : m.scores)
      o << Format("%d,%.4f,%s,%d,%d,%d,%d,%d,%d,%d,%d,%.4f\n", f.frame, f.t_s, m.name.c_str(),
               f.agents_total, f.agents_required, f.agents_optional, f.detections, f.tp, f.fp,
               f.fn, f.ignored, f.mean_error_m);
  return o.str();
}

namespace {

std::string BoxCells(const sim::BoxPx& b) {
  return b.empty() ? "-1,-1,-1,-1" : Format("%d,%d,%d,%d", b.x0, b.y0, b.x1, b.y1);
}

/// Person k's columns (empty cells when the agent has fewer people).
std::string PersonCells(const sim::AgentTruth& a, size_t k) {
  if (k >= a.people.size()) return ",,,,,,,,,";
  const sim::PersonTruth& p = a.people[k];
  return Format("%s,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f", p.pose.c_str(), p.head_W.x(),
                p.head_W.y(), p.head_W.z(), p.head_top_W.z(), p.torso_W.x(), p.torso_W.y(),
                p.torso_W.z(), p.feet_W.x(), p.feet_W.y());
}

}  // namespace

std::string TruthCsv(const RunResult& run) {
  std::ostringstream o;
  o << "frame,t_s,agent_id,kind,class,persons,group_id,moving,x_m,y_m,heading_rad,vx_mps,vy_mps,"
       "match_x_m,match_y_m,centroid_x_m,centroid_y_m,centroid_z_m,centroid_depth_m,"
       "visible_centroid_x_m,visible_centroid_y_m,visible_centroid_z_m,";
  for (const char* p : {"p0", "p1"}) {
    for (const char* c : {"pose", "head_x_m", "head_y_m", "head_z_m", "head_top_z_m", "torso_x_m", "torso_y_m",
                          "torso_z_m", "feet_x_m", "feet_y_m"}) {
      o << p << "_" << c << ",";
    }
  }
  o << "visible_px,valid_depth_px,unoccluded_px,silhouette_px,visibility,truncated,"
       "box_x0,box_y0,box_x1,box_y1,amodal_x0,amodal_y0,amodal_x1,amodal_y1\n";
  for (const sim::TruthFrame& f : run.truth)
    for (const sim::AgentTruth& a : f.agents) {
      if (!a.active) continue;
      const bool surface = a.visible_px > 0;
      auto cell = [&](double v) { return surface ? Format("%.4f", v) : std::string(); };
      o << Format("%d,%.4f,%d,%s,%s,%d,%d,%d,%.4f,%.4f,%.4f,%.4f,%.4f,", f.index, f.t_s, a.id,
                  a.kind.c_str(), a.seed_class.c_str(), a.persons, a.group_id, a.moving ? 1 : 0,
                  a.p_W.x(), a.p_W.y(), a.heading_rad, a.v_W.x(), a.v_W.y())
        << Format("%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,", a.match_W.x(), a.match_W.y(), a.centroid_W.x(),
                  a.centroid_W.y(), a.centroid_W.z(), a.centroid_depth_m)
        << cell(a.visible_centroid_W.x()) << "," << cell(a.visible_centroid_W.y()) << ","
        << cell(a.visible_centroid_W.z()) << ",";
      for (size_t k = 0; k < 2; ++k) o << PersonCells(a, k) << ",";
      o << Format("%d,%d,%d,%d,%.4f,%d,", a.visible_px, a.valid_depth_px, a.unoccluded_px,
                  a.silhouette_px, a.visibility, a.truncated ? 1 : 0)
        << BoxCells(a.box) << "," << BoxCells(a.amodal_box) << "\n";
    }
  return o.str();
}

std::string CrowdCsv(const RunResult& run) {
  std::ostringstream o;
  o << "frame,t_s,agents,persons,in_groups";
  for (const auto& d : run.scenario.world.crowd.density)
    o << "," << d.region.name << "_ppm2," << d.region.name << "_target_ppm2";
  o << ",overlapping_pairs,max_overlap_m\n";
  for (const sim::TruthFrame& f : run.truth) {
    int agents = 0, persons = 0, grouped = 0;
    for (const sim::AgentTruth& a : f.agents)
      if (a.active) ++agents, persons += a.persons, grouped += a.group_id >= 0;
    o << Format("%d,%.4f,%d,%d,%d", f.index, f.t_s, agents, persons, grouped);
    for (size_t d = 0; d < f.density_ppm2.size(); ++d)
      o << Format(",%.4f,%.4f", f.density_ppm2[d], f.density_target_ppm2[d]);
    o << Format(",%d,%.5f\n", f.overlapping_pairs, f.max_overlap_m);
  }
  return o.str();
}

std::string GroupEventsCsv(const RunResult& run) {
  auto ids = [](const std::vector<int>& v) {
    std::string s;
    for (int x : v) {
      if (!s.empty()) s += ' ';
      s += std::to_string(x);
    }
    return s;
  };
  std::ostringstream o;
  o << "t_s,type,from_groups,into_groups,agent_ids\n";
  for (const crowds::GroupEvent& e : run.group_events)
    o << Format("%.4f,%s,%s,%s,%s\n", e.time_s, std::string(crowds::GroupEventName(e.type)).c_str(),
                ids(e.from_groups).c_str(), ids(e.into_groups).c_str(), ids(e.agent_ids).c_str());
  return o.str();
}

std::string DetectionsCsv(const RunResult& run) {
  std::ostringstream o;
  o << "frame,method,detection,x_m,y_m,height_m,points,score,matched_agent_id,error_m\n";
  for (const MethodRun& m : run.methods) {
    for (size_t f = 0; f < m.outputs.size(); ++f) {
      const auto& dets = m.outputs[f].detections;
      std::vector<int> agent(dets.size(), -1);
      std::vector<double> err(dets.size(), 0.0);
      for (const auto& match : m.scores[f].matches) {
        agent[match.detection] = run.truth[f].agents[match.agent].id;
        err[match.detection] = match.error_m;
      }
      for (size_t d = 0; d < dets.size(); ++d)
        o << Format("%d,%s,%zu,%.4f,%.4f,%.3f,%d,%.3f,%d,%.4f\n", m.scores[f].frame, m.name.c_str(),
                 d, dets[d].p_W.x(), dets[d].p_W.y(), dets[d].height_m, dets[d].points,
                 dets[d].score, agent[d], err[d]);
    }
  }
  return o.str();
}

std::string TimingsCsv(const RunResult& run) {
  std::ostringstream o;
  o << "frame";
  for (const std::string& s : run.stage_order) o << "," << s << "_ms";
  o << "\n";
  for (int i = 0; i < run.frames; ++i) {
    o << i;
    for (const std::string& s : run.stage_order) {
      auto it = run.stage_ms.find(s);
      o << Format(",%.3f", it != run.stage_ms.end() && i < (int)it->second.size() ? it->second[i] : 0.0);
    }
    o << "\n";
  }
  return o.str();
}

std::string SummaryTable(const RunResult& run) {
  const Scenario& s = run.scenario;
  std::ostringstream o;
  o << Format("CrowdBench: %s  (%s, %d frames at %g Hz, %dx%d %s%s, seed %llu)\n",
           s.name.c_str(), s.AgentsText().c_str(), run.frames, s.frame_rate_hz, run.width_px,
           run.height_px, render::DepthModelName(s.sensor.model),
           s.sensor.Registration() ? " registered into its colour camera" : "",
           static_cast<unsigned long long>(s.seed));
  o << Format("%-20s %6s %6s %6s %6s %8s %9s %6s %9s %9s\n", "method", "TP", "FP", "FN", "ignored",
           "recall", "precision", "F1", "err_mean", "err_p95");
  for (const MethodRun& m : run.methods) {
    const scoring::Summary& u = m.summary;
    auto ratio = [](double v) { return std::isnan(v) ? std::string("n/a") : Format("%.3f", v); };
    o << Format("%-20s %6d %6d %6d %6d %8s %9s %6s %8.3fm %8.3fm\n", m.name.c_str(), u.tp, u.fp,
                u.fn, u.ignored, ratio(u.recall).c_str(), ratio(u.precision).c_str(),
                ratio(u.f1).c_str(), u.mean_error_m, u.p95_error_m);
  }
  if (run.methods.empty()) o << "(no perception methods)\n";
  auto ratio = [](double v) { return std::isnan(v) ? std::string("n/a") : Format("%.3f", v); };
  // Per stage (seed 001's Fig. 9): class-aware precision and recall, then the class-blind ones.
  for (const MethodRun& m : run.methods) {
    if (m.stages.empty()) continue;
    o << Format("%-20s stage     recall precision (class-blind: recall precision)  class-acc  |depth err|\n",
                m.name.c_str());
    for (const StageRun& st : m.stages) {
      const scoring::Summary &same = st.same_class_summary, &any = st.any_class_summary;
      const double depth = st.DepthAbsError_m();
      o << Format("%-20s %-9s %6s %9s             %6s %9s   %9s  %9s\n", "", st.name.c_str(),
                  ratio(same.recall).c_str(), ratio(same.precision).c_str(), ratio(any.recall).c_str(),
                  ratio(any.precision).c_str(),
                  ratio(st.ClassAccuracy()).c_str(),
                  std::isnan(depth) ? "n/a" : Format("%.3fm", depth).c_str());
    }
  }
  // Seed 002's head scoring (scoring/head_score.h): the EER and AP, the recall per pose.
  for (const MethodRun& m : run.methods) {
    if (!m.heads) continue;
    const scoring::HeadCurve& h = m.head_score.all;
    o << Format("%-20s heads within %.2f m%s: %d heads, %d TP, %d FP; AP %s; ", m.name.c_str(),
                m.head_score.match_radius_m, m.head_score.distance == scoring::HeadDistance::kBox ? " (box)" : "", h.labels, h.true_positives, h.false_positives,
                h.ap ? Format("%.3f", *h.ap).c_str() : "none");
    o << (h.eer.point ? Format("EER %.1f%% at score %.3f", 100 * h.eer.point->rate, h.eer.point->score_threshold)
                      : "no EER: " + h.eer.why_none);
    if (m.head_score_other) {
      const scoring::HeadCurve& b = m.head_score_other->all;
      o << Format("; %s reading: %d TP, AP %s, ", std::string(config::NameOf(scoring::kHeadDistanceNames, m.head_score_other->distance)).c_str(),
                  b.true_positives, b.ap ? Format("%.3f", *b.ap).c_str() : "none")
        << (b.eer.point ? Format("EER %.1f%%", 100 * b.eer.point->rate) : "no EER");
    }
    o << "\n";
    std::string poses;
    for (const scoring::HeadGroupScore& g : m.head_score.by_pose)
      poses += Format(" %s %s (%d)", g.name.empty() ? "-" : g.name.c_str(),
                      g.recall_at_eer ? Format("%.2f", *g.recall_at_eer).c_str() : "n/a", g.labels);
    if (!poses.empty()) o << Format("%-20s recall at the EER per pose (heads):%s\n", "", poses.c_str());
  }
  for (const MethodRun& m : run.methods) {
    if (!m.tracked && !m.stages.empty())
      o << Format("%-20s no track ids in its output (stage detector?): no CLEAR-MOT or HOTA\n", m.name.c_str());
    if (!m.tracked) continue;
    const scoring::MotCounts& c = m.clear_mot.all;
    o << Format("%-20s tracking at %g m: MOTA %s, MOTP %s m, %ld ID switches, HOTA %s (DetA %s, AssA %s); "
                "%d people tracked mostly / %d partly / %d lost; class right in %s of matched frames\n",
                m.name.c_str(), run.scenario.scoring.tracking_radius_m, ratio(c.Mota()).c_str(),
                ratio(c.Motp_m()).c_str(), c.idsw, ratio(m.hota.hota).c_str(), ratio(m.hota.deta).c_str(),
                ratio(m.hota.assa).c_str(), m.clear_mot.mostly_tracked, m.clear_mot.partially_tracked,
                m.clear_mot.mostly_lost, ratio(c.ClassAccuracy()).c_str());
    const robot::RobotConfig& rc = run.scenario.world.robot;
    if (const auto guided = GuidedCounts(m, rc)) {
      const scoring::MotCounts& g = guided->second;
      o << Format("%-20s the %s person (agent %d): tracked in %ld of the %ld frames scoring requires them, "
                  "%ld ID switches, class right in %s of those\n",
                  m.name.c_str(), rc.motion == robot::Motion::kGuide ? "guided" : "followed", guided->first, g.tp,
                  g.truth, g.idsw, ratio(g.ClassAccuracy()).c_str());
    }
  }
  // Seed 000's measures (docs/crowd_flow.md): of the people in range and view, per frame.
  for (const MethodRun& m : run.methods) {
    if (!m.groups) continue;
    const scoring::CrowdSummary& c = m.crowd_summary;
    const bool flow = std::any_of(m.outputs.begin(), m.outputs.end(), [](const auto& out) {
      const auto* own = out.template Extension<perception::crowd_flow::CrowdFlowOutput>();
      return own && !own->flow.empty();
    });
    auto pct = [](double v) { return std::isnan(v) ? std::string("n/a") : Format("%.1f%%", 100 * v); };
    auto shares = [&pct](const scoring::GroupShares& g) {
      return Format("detected %s (pooled %s), covered %s (pooled %s) of %ld people-frames",
                    pct(g.detected_share).c_str(), pct(g.detected_share_pooled).c_str(),
                    pct(g.covered_share).c_str(), pct(g.covered_share_pooled).c_str(), g.people);
    };
    // The moving are the method's own population (seed 000 clusters moving points); none of
    // them while people were there means the ground truth marked nobody moving.
    const std::string moving = c.moving.people > 0 || c.all.people == 0
                                   ? shares(c.moving)
                                   : std::string("none marked moving in the ground truth");
    o << Format("%-20s all, per frame: %s; moving: %s; r(covered, truth) %.3f", m.name.c_str(),
                shares(c.all).c_str(), moving.c_str(), c.covered_vs_truth_r);
    if (c.visibility_computed)
      o << Format("; hidden: %ld people-frames, covered %s (pooled %s)", c.hidden.people,
                  pct(c.hidden.covered_share).c_str(), pct(c.hidden.covered_share_pooled).c_str());
    if (c.visible_boxes.people > 0)
      o << Format("; boxes matched to the visible pixels' box instead of the amodal: detected %s",
                  pct(c.visible_boxes.detected_share).c_str());
    if (flow)
      o << Format("; ARI %.2f; false coverage %.1f%%; splits/merges %d reported, %d true, %d found",
                  c.mean_ari, 100 * c.false_coverage, c.changes.reported, c.changes.truth,
                  c.changes.truth_found);
    o << "\n";
    if (!c.visibility_note.empty()) o << Format("%-20s %s\n", m.name.c_str(), c.visibility_note.c_str());
  }
  // Why depth is missing, largest share first (docs/sensor.md).
  std::vector<std::pair<double, std::string>> reasons;
  for (const auto& [name, share] : run.invalid_fraction)
    if (share > 0) reasons.push_back({share, name});
  std::sort(reasons.rbegin(), reasons.rend());
  if (!reasons.empty()) {
    o << "invalid depth:";
    for (size_t i = 0; i < reasons.size(); ++i)
      o << (i ? ", " : " ") << reasons[i].second << Format(" %.2f%%", 100 * reasons[i].first);
    o << " of all pixels\n";
  }
  o << HealthWarnings(run);
  const RobotRun robot = RobotRunOf(run);
  o << Format("robot: %s, drove %.1f m", std::string(config::NameOf(robot::kMotionNames, s.world.robot.motion)).c_str(),
              robot.distance_m);
  if (robot.frames_blocked > 0) o << Format(", waited for someone in its way in %d frames", robot.frames_blocked);
  if (robot.min_clearance_m < 1e8)
    o << Format("; closest person %.2f m from its footprint (agent %d, frame %d)", robot.min_clearance_m,
                robot.min_clearance_agent_id, robot.min_clearance_frame);
  if (s.world.robot.odometry.Enabled())
    o << Format("; odometry off by %.3f m, %.2f deg at the end (max %.3f m, %.2f deg)",
                robot.final_position_error_m, robot.final_heading_error_deg,
                robot.max_position_error_m, robot.max_heading_error_deg);
  o << "\n";
  o << Format("match radius %.2f m; an agent counts when >= %.0f%% visible and >= %d px%s\n",
              s.scoring.match_radius_m, 100 * s.scoring.min_visibility, s.scoring.min_visible_px,
              s.scoring.require_valid_depth ? " with valid depth" : "");
  return o.str();
}

std::string ProfileTable(const RunResult& run) {
  std::ostringstream o;
  o << Format("per-frame time over %d frames, %dx%d, %u hardware threads, GL: %s\n", run.frames,
           run.width_px, run.height_px, std::thread::hardware_concurrency(),
           run.gl_renderer.c_str());
  o << Format("%-32s %10s %10s %10s\n", "stage", "median_ms", "mean_ms", "p90_ms");
  double total = 0;
  for (const std::string& stage : run.stage_order) {
    auto it = run.stage_ms.find(stage);
    if (it == run.stage_ms.end()) continue;
    const StageStats st = StatsOf(it->second);
    total += st.mean_ms;
    o << Format("%-32s %10.2f %10.2f %10.2f\n", stage.c_str(), st.median_ms, st.mean_ms, st.p90_ms);
  }
  o << Format("%-32s %10s %10.2f %10s  (%.1f frames/s)\n", "total", "", total, "",
           total > 0 ? 1000.0 / total : 0.0);
  double passes = 0;
  for (int p : run.visibility_passes) passes += p;
  if (!run.visibility_passes.empty())
    o << Format("ground_truth: %.1f extra id passes per frame for the visibility\n",
             passes / run.visibility_passes.size());
  const SensorShare share = SensorCostShare(run);
  if (share.render_ms > 0)
    o << Format("sensor model: %.2f ms median = %.1f%% of the render it post-processes "
                "(render_rgb + depth + segmentation, %.2f ms)%s\n",
                share.sensor_ms, 100.0 * share.sensor_ms / share.render_ms, share.render_ms,
                share.projector_ms > 0
                    ? Format("; projector depth pass %.2f ms", share.projector_ms).c_str()
                    : "");
  for (const MethodRun& m : run.methods) {
    std::map<std::string, std::vector<double>> inner;
    for (const auto& out : m.outputs)
      for (const auto& [k, v] : out.stage_ms) inner[k].push_back(v);
    for (const auto& [k, v] : inner) {
      const StageStats st = StatsOf(v);
      o << Format("  %-30s %10.2f %10.2f %10.2f\n", (m.name + "/" + k).c_str(), st.median_ms,
               st.mean_ms, st.p90_ms);
    }
    std::map<std::string, std::vector<double>> counts;
    for (const auto& out : m.outputs)
      for (const auto& [k, v] : out.counts) counts[k].push_back(v);
    for (const auto& [k, v] : counts)
      o << Format("  %-30s %10.0f (median count)\n", (m.name + "/" + k).c_str(),
                  StatsOf(v).median_ms);
  }
  return o.str();
}

}  // namespace crowdbench::apps

#include "apps/edge_cases.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <span>
#include <sstream>

#include "apps/methods.h"
#include "apps/processes.h"
#include "apps/scenario.h"
#include "common/error.h"
#include "common/files.h"
#include "common/format.h"
#include "common/rng.h"
#include "common/stopwatch.h"
#include "crowds/agent.h"
#include "crowds/kinds.h"

namespace crowdbench::apps {
namespace fs = std::filesystem;
using crowds::AgentKind;
using json = nlohmann::json;

namespace {

constexpr const char* kMarkerFile = "edge_cases.json";  // marks a folder of crowdbench edge-cases

// Every case: 2 s at 15 Hz (30 frames), the sensor of configs/l_shaped_group.yaml on a robot
// standing at the origin, looking along +x.
constexpr double kDuration_s = 2.0;
constexpr double kFrameRate_hz = 15.0;
constexpr int kFrames = 30;  // duration_s × frame_rate_hz
constexpr double kRobotRadius_m = 0.25;   // robot.footprint.radius_m's default
constexpr double kClearance_m = 0.05;     // kept between footprints and the robot, beyond its rule
constexpr double kStandBelow_mps = 0.1;   // slower: the agent stands (a one-point path)
constexpr double kTouchTolerance_m = 0.002;  // positions are written to the millimetre

// The search: three agents, each at a range and bearing (the sensor's horizontal half-view is
// 29 deg) at mid-run, walking a straight line through that point.
constexpr int kSearchAgents = 3;
constexpr double kMinRange_m = 0.8, kMaxRange_m = 6.0;
constexpr double kMaxBearing_deg = 28.0;
constexpr double kMaxSpeed_mps = 1.5;
constexpr std::array<AgentKind, 6> kSearchKinds = {AgentKind::kPerson, AgentKind::kChild,
                                                    AgentKind::kWheelchair, AgentKind::kPushWheelchair,
                                                    AgentKind::kCrutches, AgentKind::kWalkingFrame};
// The cross-entropy method (Rubinstein & Kroese 2004): after each generation the best cases so
// far refit independent Gaussians (and the kinds' frequencies), smoothed with the previous fit.
constexpr double kEliteShare = 0.3;  // of a generation's size: how many elites
constexpr double kSmoothing = 0.7;   // weight of the new fit
constexpr double kMinSd = 0.05;      // in units of each parameter's range: keeps exploring
constexpr int kMaxDraws = 1000;      // draws per case until a scene without overlaps

const std::vector<std::string> kMeasures = {"recall", "precision", "f1", "groups.all.detected_share",
                                            "groups.all.covered_share"};

std::string KindText(AgentKind k) { return std::string(crowds::KindName(k)); }
double Round(double v, double step) { return std::round(v / step) * step; }
double WrapDeg(double deg) { return deg - 360.0 * std::floor((deg + 180.0) / 360.0); }
Eigen::Vector2d Direction(double heading_deg) {
  const double a = heading_deg * M_PI / 180.0;
  return {std::cos(a), std::sin(a)};
}

// ---------------------------------------------------------------------------------------------
// Scenes: agents on straight lines, each given where it is at mid-run.

struct Walker {
  int id = 1;
  AgentKind kind = AgentKind::kPerson;
  Eigen::Vector2d mid_m{0, 0};  // where it is at t = kDuration_s / 2
  double heading_deg = 0;       // its walking direction (standing: the way it faces)
  double speed_mps = 0;         // below kStandBelow_mps: it stands at mid_m

  bool stands() const { return speed_mps < kStandBelow_mps; }
  Eigen::Vector2d start() const { return stands() ? mid_m : mid_m - Direction(heading_deg) * speed_mps * kDuration_s / 2; }
  Eigen::Vector2d end() const { return stands() ? mid_m : mid_m + Direction(heading_deg) * speed_mps * kDuration_s / 2; }
  Eigen::Vector2d At(double t_s) const { return start() + (end() - start()) * std::clamp(t_s / kDuration_s, 0.0, 1.0); }
  double stature_m() const { return crowds::Profile(kind).height_mean_m; }  // the file sets none
};

struct Scene {
  std::vector<Walker> walkers;
  std::vector<std::vector<int>> groups;  // ids; ground-truth groups
};

double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Whether the scene can be run as it is: every walker's path clears the robot by its footprint
// (the scenario parser's rule, plus kClearance_m), and no two footprints overlap at any time
// (they may touch): scripted agents walk through each other, which no sensor ever sees.
bool Feasible(const Scene& s, std::string* why) {
  for (const Walker& w : s.walkers) {
    const double need = kRobotRadius_m + crowds::FootprintBoundRadius(w.kind, w.stature_m()) + kClearance_m;
    if (SegmentDistance({0, 0}, w.start(), w.end()) < need) {
      *why = Format("agent %d comes within %.2f m of the robot", w.id, need);
      return false;
    }
  }
  constexpr int kSteps = 60;
  for (int k = 0; k <= kSteps; ++k) {
    const double t = kDuration_s * k / kSteps;
    for (size_t i = 0; i < s.walkers.size(); ++i)
      for (size_t j = i + 1; j < s.walkers.size(); ++j) {
        const Walker &a = s.walkers[i], &b = s.walkers[j];
        for (const crowds::FootprintDisc& da : crowds::Footprint(a.kind, a.stature_m()))
          for (const crowds::FootprintDisc& db : crowds::Footprint(b.kind, b.stature_m())) {
            const Eigen::Vector2d ca = a.At(t) + Direction(a.heading_deg) * da.forward_m;
            const Eigen::Vector2d cb = b.At(t) + Direction(b.heading_deg) * db.forward_m;
            if ((ca - cb).norm() < da.radius_m + db.radius_m - kTouchTolerance_m) {
              *why = Format("agents %d and %d overlap at %.2f s", a.id, b.id, t);
              return false;
            }
          }
      }
  }
  return true;
}

std::string Point(const Eigen::Vector2d& p) { return Format("[%.3f, %.3f]", p.x(), p.y()); }

// A standalone scenario file of the scene: everything a replay needs is in it.
std::string SceneYaml(const Scene& s, const std::string& name, const std::string& comment,
                      const std::string& method, uint64_t seed) {
  std::ostringstream y;
  y << "# crowdbench edge-cases: " << comment << "\n"
    << "# Replay: crowdbench run THIS_FILE (" << kFrames << " frames; the seed is below).\n"
    << "name: " << name << "\nseed: " << seed << "\n"
    << Format("duration_s: %g\nframe_rate_hz: %g\n", kDuration_s, kFrameRate_hz)
    << "scene:\n  hall: {min_m: [-1.5, -5.5], max_m: [10.0, 5.5]}\n"
    << "sensor: {model: kinect_v1, height_m: 1.2, pitch_deg: -8.0}\n"
    << "agents:\n";
  for (const Walker& w : s.walkers) {
    y << "  - {id: " << w.id << ", kind: " << KindText(w.kind);
    if (w.stands())
      y << ", path_m: [" << Point(w.mid_m) << "], facing_deg: " << Format("%.1f", WrapDeg(w.heading_deg)) << "}\n";
    else
      y << ", path_m: [" << Point(w.start()) << ", " << Point(w.end()) << "], speed_mps: "
        << Format("%.2f", w.speed_mps) << "}\n";
  }
  if (!s.groups.empty()) {
    y << "groups:\n";
    for (size_t g = 0; g < s.groups.size(); ++g) {
      y << "  - {id: " << g + 1 << ", agents: [";
      for (size_t i = 0; i < s.groups[g].size(); ++i) y << (i ? ", " : "") << s.groups[g][i];
      y << "]}\n";
    }
  }
  y << "perception: {methods: [" << method << "]}\n";
  return y.str();
}

// The case's scenario, checked by the scenario parser (and the scene by Feasible) now, so that
// a bad case stops everything before a run starts.
GeneratedCase MakeCase(const Scene& s, const std::string& name, const std::string& family,
                       const std::string& parameters, int generation, const std::string& comment,
                       const std::string& method, uint64_t seed) {
  std::string why;
  CB_CHECK(Feasible(s, &why), "edge-cases: case " << name << " (" << parameters << "): " << why);
  GeneratedCase c{name, family, parameters, generation, SceneYaml(s, name, comment, method, seed)};
  try {
    CB_CHECK(ParseScenario(c.yaml, "edge case " + name).frame_count() == kFrames, "not " << kFrames << " frames");
  } catch (const Error& e) {
    throw Error("edge-cases: case " + name + " (" + parameters + ") does not parse: " + e.what());
  }
  return c;
}

// ---------------------------------------------------------------------------------------------
// The families of the seed papers. Every one is a formation placed in the sensor's frame (x
// along the optical axis, y to its left) that walks as one: each member at `speed` along
// `heading` (0: away from the sensor, 90: to its left, 180: towards it), through its place at
// mid-run. `distance` is how far the formation's front lies from the sensor; `offset` is a
// lateral shift of the person at risk (what it means is said per family).

struct FamilyParams {
  double distance_m, offset_m, speed_mps, heading_deg;
};

Walker At(int id, AgentKind kind, double x, double y, const FamilyParams& p) {
  return {id, kind, {Round(x, 0.001), Round(y, 0.001)}, p.heading_deg, p.speed_mps};
}

// Seed 000 Ch. 1.4, Fig. 1: an L-shaped group of three, two side by side and the third 0.9 m
// behind the one on the left, `offset` to the side of it: a planner that takes the space behind
// the leading row as free meets the concealed third. As configs/l_shaped_group.yaml.
Scene LShapedGroup(const FamilyParams& p) {
  const double d = p.distance_m;
  return {{At(1, AgentKind::kPerson, d, 0.375, p), At(2, AgentKind::kPerson, d, -0.375, p),
           At(3, AgentKind::kPerson, d + 0.9, 0.375 + p.offset_m, p)},
          {{1, 2, 3}}};
}

// Seed 000 Sec. 6.3, Fig. 9f: the SPENCER detectors found an adult but missed the child beside
// them (1.30 m, not an adult's size); here the child walks 0.7 m behind the adult, `offset` to
// the side, a family of two.
Scene ChildBehindAdult(const FamilyParams& p) {
  const double d = p.distance_m;
  return {{At(1, AgentKind::kPerson, d, 0.0, p), At(2, AgentKind::kChild, d + 0.7, p.offset_m, p)}, {{1, 2}}};
}

// Seed 000 Ch. 7 (Discussion): "a person on the edge of one group is occluded by a person in
// another group ahead of them and is far enough to not be included in this person's polygon".
// Group 1 walks in front; group 2 1.5 m behind it (beyond crowd_flow's 0.9 m extension), its
// edge member `offset` to the side of the line of sight past the leader of group 1.
Scene TrailingMember(const FamilyParams& p) {
  const double d = p.distance_m;
  return {{At(1, AgentKind::kPerson, d, 0.0, p), At(2, AgentKind::kPerson, d, -0.75, p),
           At(3, AgentKind::kPerson, d + 1.5, p.offset_m, p), At(4, AgentKind::kPerson, d + 1.5, p.offset_m + 0.75, p)},
          {{1, 2}, {3, 4}}};
}

// Seed 001 Sec. 4.4: in the guidance runs the robot lost its follower three times, "the people
// came too close to the camera and were therefore not detected for multiple frames". One
// person near the sensor, `offset` to the side.
Scene TooClose(const FamilyParams& p) { return {{At(1, AgentKind::kPerson, p.distance_m, p.offset_m, p)}, {}}; }

// Seed 001 Sec. 4.1 (its five classes) and 4.4 (two of the lost followers pushed a wheelchair):
// a push_wheelchair walking away puts its pusher between the sensor and the seated person, and
// a wheelchair user 1.6 m beyond it is hidden behind both; `offset` shifts the pair sideways.
Scene PusherHidesWheelchair(const FamilyParams& p) {
  const double d = p.distance_m;
  return {{At(1, AgentKind::kPushWheelchair, d, p.offset_m, p), At(2, AgentKind::kWheelchair, d + 1.6, p.offset_m, p)}, {}};
}

// Seed 002 Sec. III-C, Fig. 3: "Two people are merged into one cluster due to contact". Two
// people side by side, `offset` the gap between their footprints (0: touching).
Scene PeopleInContact(const FamilyParams& p) {
  const double r = crowds::Footprint(AgentKind::kPerson, crowds::Profile(AgentKind::kPerson).height_mean_m)[0].radius_m;
  const double half = r + p.offset_m / 2;
  return {{At(1, AgentKind::kPerson, p.distance_m, half, p), At(2, AgentKind::kPerson, p.distance_m, -half, p)}, {{1, 2}}};
}

struct Family {
  const char* name;
  const char* source;
  FamilyParams base;
  FamilyParams changed;  // each variant takes one of these in place of the base's value
  Scene (*make)(const FamilyParams&);
};

// The fixed grid (docs/edge_cases.md): the base case and four variants, each changing one value.
const std::vector<Family>& Families() {
  static const std::vector<Family> families = {
      {"l_shaped_group", "seed 000 Ch. 1.4, Fig. 1", {4.0, 0.05, 1.2, 180}, {2.5, 0.35, 0.4, 0}, LShapedGroup},
      {"child_behind_adult", "seed 000 Sec. 6.3, Fig. 9f", {3.0, 0.1, 1.0, 180}, {5.0, 0.4, 0.0, 90}, ChildBehindAdult},
      {"trailing_member", "seed 000 Ch. 7", {2.5, 0.0, 1.0, 180}, {4.0, 0.3, 1.5, 0}, TrailingMember},
      {"too_close", "seed 001 Sec. 4.4", {1.0, 0.0, 0.3, 180}, {0.85, 0.4, 0.0, 90}, TooClose},
      {"pusher_hides_wheelchair", "seed 001 Sec. 4.1, 4.4", {2.5, 0.0, 0.8, 0}, {4.0, 0.4, 0.0, 180}, PusherHidesWheelchair},
      {"people_in_contact", "seed 002 Sec. III-C, Fig. 3", {3.0, 0.0, 1.0, 180}, {5.0, 0.15, 0.0, 90}, PeopleInContact},
  };
  return families;
}

std::string ParamsText(const FamilyParams& p) {
  return Format("distance %.2f m, offset %.2f m, %s, heading %.0f deg", p.distance_m, p.offset_m,
                p.speed_mps < kStandBelow_mps ? "standing" : Format("speed %.2f m/s", p.speed_mps).c_str(), p.heading_deg);
}

// ---------------------------------------------------------------------------------------------
// The search space: per agent four numbers in [0, 1] (range, bearing, heading, speed) and a kind.

struct Draw {
  std::array<std::array<double, 4>, kSearchAgents> u{};
  std::array<int, kSearchAgents> kind{};  // index into kSearchKinds
};
constexpr int kHeading = 2;  // the circular one of the four

struct Distribution {  // the cross-entropy method's sampling distribution
  std::array<std::array<double, 4>, kSearchAgents> mean, sd;
  std::array<std::array<double, kSearchKinds.size()>, kSearchAgents> kind_p;
  Distribution() {
    for (auto& m : mean) m.fill(0.5);
    for (auto& s : sd) s.fill(std::sqrt(1.0 / 12.0));  // the uniform's
    for (auto& p : kind_p) p.fill(1.0 / kSearchKinds.size());
  }
};

Scene SceneOf(const Draw& d) {
  Scene s;
  for (int i = 0; i < kSearchAgents; ++i) {
    const auto& u = d.u[i];
    const double range = kMinRange_m + u[0] * (kMaxRange_m - kMinRange_m);
    const double bearing = (-kMaxBearing_deg + u[1] * 2 * kMaxBearing_deg) * M_PI / 180.0;
    const double speed = Round(u[3] * kMaxSpeed_mps, 0.01);
    s.walkers.push_back({i + 1, kSearchKinds[d.kind[i]],
                         {Round(range * std::cos(bearing), 0.001), Round(range * std::sin(bearing), 0.001)},
                         Round(-180.0 + 360.0 * u[kHeading], 0.1), speed < kStandBelow_mps ? 0.0 : speed});
  }
  return s;
}

std::string DrawText(const Scene& s) {
  std::string text;
  for (const Walker& w : s.walkers) {
    text += Format("%s%d %s %.2f m at %+.0f deg, ", text.empty() ? "" : "; ", w.id, KindText(w.kind).c_str(),
                   w.mid_m.norm(), std::atan2(w.mid_m.y(), w.mid_m.x()) * 180.0 / M_PI);
    text += w.stands() ? Format("standing, facing %.0f deg", w.heading_deg)
                       : Format("heading %.0f deg, %.2f m/s", w.heading_deg, w.speed_mps);
  }
  return text;
}

int DrawKind(Rng& rng, const std::array<double, kSearchKinds.size()>& p) {
  double u = rng.Uniform();
  for (size_t k = 0; k + 1 < p.size(); ++k) {
    if (u < p[k]) return static_cast<int>(k);
    u -= p[k];
  }
  return static_cast<int>(p.size()) - 1;
}

// One draw: uniform over the space (generation 0 and `random`), or from the fitted distribution.
Draw DrawOnce(Rng& rng, const Distribution* fit) {
  Draw d;
  for (int i = 0; i < kSearchAgents; ++i) {
    for (int k = 0; k < 4; ++k) {
      if (!fit) {
        d.u[i][k] = rng.Uniform();
      } else if (k == kHeading) {
        const double h = rng.Normal(fit->mean[i][k], fit->sd[i][k]);
        d.u[i][k] = h - std::floor(h);
      } else {
        d.u[i][k] = std::clamp(rng.Normal(fit->mean[i][k], fit->sd[i][k]), 0.0, 1.0);
      }
    }
    d.kind[i] = fit ? DrawKind(rng, fit->kind_p[i]) : static_cast<int>(rng.Uniform() * kSearchKinds.size());
  }
  // Agent 1 is the nearest, agent 3 the farthest: the same slot plays the same part in every
  // draw (an occluder in front, someone behind), so that fitting slot by slot means something.
  std::array<int, kSearchAgents> order;
  for (int i = 0; i < kSearchAgents; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return d.u[a][0] < d.u[b][0]; });
  Draw sorted;
  for (int i = 0; i < kSearchAgents; ++i) sorted.u[i] = d.u[order[i]], sorted.kind[i] = d.kind[order[i]];
  return sorted;
}

// Redrawn until its scene is feasible (rejection keeps the draws inside the same space).
Draw DrawFeasible(Rng& rng, const Distribution* fit) {
  std::string why;
  for (int attempt = 0; attempt < kMaxDraws; ++attempt) {
    const Draw d = DrawOnce(rng, fit);
    if (Feasible(SceneOf(d), &why)) return d;
  }
  throw Error(Format("edge-cases: no scene without overlaps in %d draws (the last: %s)", kMaxDraws, why.c_str()));
}

// The elites: the lowest scores of every search case so far, as many as kEliteShare of a
// generation (at least two); cases without a score are never elites. None when fewer than two
// have a score. Keeping the best of earlier generations suits budgets of a few generations.
std::vector<const Draw*> Elites(const std::vector<Draw>& draws, std::span<const EdgeCase> results, int population) {
  std::vector<size_t> scored;
  for (size_t i = 0; i < draws.size(); ++i)
    if (results[i].score) scored.push_back(i);
  std::stable_sort(scored.begin(), scored.end(), [&](size_t a, size_t b) { return *results[a].score < *results[b].score; });
  const size_t n = std::max<size_t>(2, static_cast<size_t>(std::ceil(kEliteShare * population)));
  std::vector<const Draw*> elites;
  for (size_t k = 0; scored.size() >= 2 && k < std::min(n, scored.size()); ++k) elites.push_back(&draws[scored[k]]);
  return elites;
}

// The elites' fit, smoothed with the previous one (kept as it is without elites). The heading
// is an angle: its circular mean and spread.
Distribution Refit(const Distribution& old, const std::vector<const Draw*>& elites) {
  Distribution fit = old;
  if (elites.empty()) return fit;
  const double n = static_cast<double>(elites.size());
  for (int i = 0; i < kSearchAgents; ++i) {
    for (int k = 0; k < 4; ++k) {
      double mean = 0, sd = 0;
      if (k == kHeading) {
        double c = 0, s = 0;
        for (const Draw* e : elites) c += std::cos(2 * M_PI * e->u[i][k]) / n, s += std::sin(2 * M_PI * e->u[i][k]) / n;
        const double r = std::min(1.0, std::hypot(c, s));
        mean = std::atan2(s, c) / (2 * M_PI);
        sd = r > 0 ? std::min(0.5, std::sqrt(-2 * std::log(r)) / (2 * M_PI)) : 0.5;
        const double step = mean - old.mean[i][k];
        const double m = old.mean[i][k] + kSmoothing * (step - std::round(step));  // the short way round
        fit.mean[i][k] = m - std::floor(m);
      } else {
        for (const Draw* e : elites) mean += e->u[i][k] / n;
        for (const Draw* e : elites) sd += (e->u[i][k] - mean) * (e->u[i][k] - mean) / n;
        sd = std::sqrt(sd);
        fit.mean[i][k] = kSmoothing * mean + (1 - kSmoothing) * old.mean[i][k];
      }
      fit.sd[i][k] = std::max(kMinSd, kSmoothing * sd + (1 - kSmoothing) * old.sd[i][k]);
    }
    for (size_t k = 0; k < kSearchKinds.size(); ++k) {
      double share = 0;
      for (const Draw* e : elites) share += (e->kind[i] == static_cast<int>(k)) / n;
      fit.kind_p[i][k] = kSmoothing * share + (1 - kSmoothing) * old.kind_p[i][k];
    }
  }
  return fit;
}

// Generation sizes: a population of budget / 4 (4 to 20), the last one what is left.
std::vector<int> Generations(int budget) {
  const int population = std::clamp(budget / 4, 4, 20);
  std::vector<int> sizes;
  for (int left = budget; left > 0; left -= population) sizes.push_back(std::min(left, population));
  return sizes;
}

// ---------------------------------------------------------------------------------------------
// Runs and their scores.

// methods[NAME].<measure> of a report: a number, null (nothing to score), or why it is neither.
void ReadScore(const std::string& report, const EdgeCaseOptions& o, EdgeCase* c) {
  const json j = json::parse(report, nullptr, false);
  const json* at = nullptr;
  if (j.is_object() && j.contains("methods") && j["methods"].is_array())
    for (const json& m : j["methods"])
      if (m.is_object() && m.contains("name") && m["name"] == o.method) at = &m;
  std::istringstream path(o.measure);
  for (std::string key; at && std::getline(path, key, '.');)
    at = at->is_object() && at->contains(key) ? &(*at)[key] : nullptr;
  if (at && at->is_number()) {
    c->score = at->get<double>();
  } else if (at && at->is_null()) {
    c->note = o.measure == "recall" ? "nobody to score: no person was required in any frame"
                                    : "no score: " + o.measure + " is null in report.json (nothing to score)";
  } else {
    c->note = "error: report.json has no number at methods." + o.method + "." + o.measure;
  }
}

// The frame in which the method missed most people (frames.csv's fn), and how many frames missed any.
void ReadMisses(const fs::path& frames_csv, const std::string& method, EdgeCase* c) {
  std::string text;
  try {
    text = ReadFile(frames_csv, 256u << 20);
  } catch (const Error&) {
    return;
  }
  std::istringstream in(text);
  std::string line, cell;
  std::getline(in, line);
  std::map<std::string, size_t> col;
  std::istringstream header(line);
  for (size_t i = 0; std::getline(header, cell, ','); ++i) col[cell] = i;
  if (!col.count("frame") || !col.count("method") || !col.count("fn")) return;
  int most = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream row(line);
    while (std::getline(row, cell, ',')) cells.push_back(cell);
    if (cells.size() <= std::max({col["frame"], col["method"], col["fn"]}) || cells[col["method"]] != method) continue;
    const int fn = std::atoi(cells[col["fn"]].c_str());
    c->missed_frames += fn > 0;
    if (fn > most) most = fn, c->worst_frame = std::atoi(cells[col["frame"]].c_str());
  }
}

// Runs the cases (`jobs` at a time), each from DIR/runs/<name>.yaml into DIR/runs/<name>/.
std::vector<EdgeCase> RunCases(const std::vector<GeneratedCase>& cases, const EdgeCaseOptions& o, int* done, int total) {
  std::vector<EdgeCase> results(cases.size());
  std::vector<ProcessTask> tasks;
  for (size_t i = 0; i < cases.size(); ++i) {
    const GeneratedCase& g = cases[i];
    EdgeCase& c = results[i];
    c.name = g.name, c.family = g.family, c.parameters = g.parameters, c.generation = g.generation;
    c.yaml = o.out / "runs" / (g.name + ".yaml");
    c.run = o.out / "runs" / g.name;
    WriteFileAtomic(c.yaml, g.yaml);
    ProcessTask t;
    t.args = {"run", c.yaml.string(), "--out", c.run.string(), "--force"};
    t.log = o.out / "runs" / (g.name + ".log");
    std::error_code ec;
    fs::remove(t.log, ec);  // an earlier edge-cases' log of the same case
    tasks.push_back(std::move(t));
  }
  const auto started = [&](size_t i) {
    std::fprintf(stderr, "edge-cases: %s (%d of %d)\n", cases[i].name.c_str(), *done + static_cast<int>(i) + 1, total);
  };
  const auto ended = [&](const ProcessEnd& end) {
    EdgeCase& c = results[end.index];
    if (end.exit_status != 0) {
      c.note = "error: " + LastLogLine(tasks[end.index].log);
      return;
    }
    try {
      ReadScore(ReadFile(c.run / "report.json", 256u << 20), o, &c);
    } catch (const Error& e) {
      c.note = std::string("error: ") + e.what();
    }
    ReadMisses(c.run / "frames.csv", o.method, &c);
  };
  RunProcesses(o.binary, tasks, o.jobs, started, ended);
  *done += static_cast<int>(cases.size());
  return results;
}

// ---------------------------------------------------------------------------------------------
// DIR and what is written there.

// Files an earlier edge-cases wrote here (its edge_cases.json lists them): its kept cases and
// pictures, its scenario files and logs. Run folders stay (each is replaced by --force when
// its case runs again).
void RemoveEarlierFiles(const fs::path& out) {
  json old;
  try {
    old = json::parse(ReadFile(out / kMarkerFile, 256u << 20), nullptr, false);
  } catch (const Error&) {
    return;
  }
  if (!old.is_object() || !old.contains("cases") || !old["cases"].is_array()) return;
  for (const json& c : old["cases"])
    for (const char* key : {"yaml", "picture", "scenario", "log"}) {
      if (!c.is_object() || !c.contains(key) || !c[key].is_string()) continue;
      const fs::path p = c[key].get<std::string>();
      const std::string top = p.begin() == p.end() ? "" : p.begin()->string();
      if (std::distance(p.begin(), p.end()) != 2 || (top != "cases" && top != "runs") ||
          p.filename() != PortableFileName(p.filename().string()))
        continue;  // not a name this command writes: cases/NAME or runs/NAME
      std::error_code ec;
      if (fs::is_regular_file(fs::symlink_status(out / p, ec))) fs::remove(out / p, ec);
    }
}

// `out` made, or taken when it is empty or an earlier edge-cases' (it holds edge_cases.json).
void PrepareOut(const EdgeCaseOptions& o) {
  std::error_code ec;
  if (fs::exists(fs::symlink_status(o.out, ec))) {
    CB_CHECK(fs::is_directory(fs::symlink_status(o.out, ec)), o.out.string() << " exists and is not a folder");
    const bool ours = fs::is_regular_file(o.out / kMarkerFile, ec);
    CB_CHECK(ours || fs::is_empty(o.out, ec), o.out.string() << " exists and is not a folder of crowdbench edge-cases (no "
                                                             << kMarkerFile << "): it is not used");
    if (ours) RemoveEarlierFiles(o.out);
  }
  for (const char* sub : {"", "runs", "cases"}) {
    fs::create_directories(o.out / sub, ec);
    CB_CHECK(!ec, "cannot create " << (o.out / sub).string() << ": " << ec.message());
  }
}

std::string Relative(const fs::path& p, const fs::path& out) { return p.empty() ? "" : p.lexically_relative(out).string(); }

json ResultJson(const EdgeCaseResult& r, const fs::path& out, const std::vector<std::string>& families,
                const std::string& state) {
  json cases = json::array();
  for (size_t i = 0; i < r.cases.size(); ++i) {
    const EdgeCase& c = r.cases[i];
    cases.push_back({{"rank", i + 1}, {"name", c.name}, {"family", c.family}, {"generation", c.generation},
                     {"parameters", c.parameters}, {"score", c.score ? json(*c.score) : json(nullptr)},
                     {"note", c.note}, {"kept", c.kept}, {"worst_frame", c.worst_frame},
                     {"missed_frames", c.missed_frames}, {"yaml", Relative(c.yaml, out)},
                     {"picture", Relative(c.picture, out)}, {"run", Relative(c.run, out)},
                     {"scenario", "runs/" + c.name + ".yaml"}, {"log", "runs/" + c.name + ".log"}});
  }
  const EdgeSearchSummary& s = r.summary;
  return {{"written_by", "crowdbench edge-cases"}, {"state", state}, {"method", r.method},
          {"measure", r.measure}, {"search", EdgeSearchName(r.search)}, {"budget_runs", r.budget_runs},
          {"seed", r.seed}, {"keep_below", r.keep_below}, {"families", families}, {"seconds", r.seconds},
          {"search_summary",
           {{"runs", s.runs}, {"lowest", s.lowest ? json(*s.lowest) : json(nullptr)}, {"lowest_case", s.lowest_case},
            {"lowest_at_run", s.lowest_at_run},
            {"mean_of_5_lowest", s.mean_lowest5 ? json(*s.mean_lowest5) : json(nullptr)}, {"below_half", s.below_half}}},
          {"cases", cases}};
}

std::string Csv(const EdgeCaseResult& r, const fs::path& out) {
  const auto quoted = [](std::string s) {
    std::replace(s.begin(), s.end(), '"', '\'');
    return "\"" + s + "\"";
  };
  std::string csv = "rank,case,family,generation,score,note,kept,worst_frame,missed_frames,yaml,picture,parameters\n";
  for (size_t i = 0; i < r.cases.size(); ++i) {
    const EdgeCase& c = r.cases[i];
    csv += Format("%zu,%s,%s,%d,%s,%s,%d,%d,%d,%s,%s,%s\n", i + 1, c.name.c_str(), c.family.c_str(), c.generation,
                  c.score ? Format("%.17g", *c.score).c_str() : "", quoted(c.note).c_str(), c.kept ? 1 : 0,
                  c.worst_frame, c.missed_frames, Relative(c.yaml, out).c_str(), Relative(c.picture, out).c_str(),
                  quoted(c.parameters).c_str());
  }
  return csv;
}

// Worst first; then the cases without a score (nobody to score before failed runs); ties in
// the order the cases ran.
void Rank(std::vector<EdgeCase>* cases) {
  const auto tier = [](const EdgeCase& c) { return c.score ? 0 : c.note.rfind("error:", 0) == 0 ? 2 : 1; };
  std::stable_sort(cases->begin(), cases->end(), [&](const EdgeCase& a, const EdgeCase& b) {
    if (tier(a) != tier(b)) return tier(a) < tier(b);
    return a.score && b.score && *a.score < *b.score;
  });
}

EdgeSearchSummary Summarise(const std::vector<EdgeCase>& in_run_order) {
  EdgeSearchSummary s;
  std::vector<double> scores;
  for (const EdgeCase& c : in_run_order) {
    if (c.family != "search" || !c.score) continue;
    scores.push_back(*c.score);
    ++s.runs;
    s.below_half += *c.score < 0.5;
    if (!s.lowest || *c.score < *s.lowest) s.lowest = *c.score, s.lowest_case = c.name, s.lowest_at_run = s.runs;
  }
  std::sort(scores.begin(), scores.end());
  if (!scores.empty()) {
    const size_t n = std::min<size_t>(5, scores.size());
    double sum = 0;
    for (size_t i = 0; i < n; ++i) sum += scores[i];
    s.mean_lowest5 = sum / n;
  }
  return s;
}

// A kept case: its scenario (with its score as a comment, which the run ignores) and its run's
// top-down picture (every track, every detection) in DIR/cases/.
void Keep(EdgeCase* c, const EdgeCaseOptions& o) {
  const fs::path yaml = o.out / "cases" / (c->name + ".yaml");
  WriteFileAtomic(yaml, Format("# Scored: %s %s %.17g (seed %llu).\n", o.method.c_str(), o.measure.c_str(), *c->score,
                               static_cast<unsigned long long>(o.seed)) +
                            ReadFile(c->yaml));
  c->yaml = yaml;
  std::error_code ec;
  if (fs::is_regular_file(c->run / "topdown.png", ec)) {
    c->picture = o.out / "cases" / (c->name + ".png");
    WriteFileAtomic(c->picture, ReadFile(c->run / "topdown.png", 256u << 20));
  }
}

void CheckOptions(const EdgeCaseOptions& o) {
  const perception::MethodInfo* m = BuiltInMethods().Find(o.method);
  std::string names;
  for (const std::string& n : BuiltInMethods().Names()) names += (names.empty() ? "" : ", ") + n;
  CB_CHECK(m, "edge-cases: --method " << (o.method.empty() ? "\"\"" : o.method) << " is not a method (allowed: " << names << ")");
  std::string measures;
  for (const std::string& n : kMeasures) measures += (measures.empty() ? "" : ", ") + n;
  CB_CHECK(std::find(kMeasures.begin(), kMeasures.end(), o.measure) != kMeasures.end(),
           "edge-cases: --measure " << o.measure << " is not a measure (allowed: " << measures << ")");
  CB_CHECK(o.measure.rfind("groups.", 0) != 0 || m->capabilities.reports_groups,
           "edge-cases: --measure " << o.measure << ": " << o.method << " reports no groups");
  CB_CHECK(o.budget_runs >= 0 && o.budget_runs <= 10000, "edge-cases: --budget " << o.budget_runs << " is out of range [0, 10000]");
  CB_CHECK(o.jobs >= 1 && o.jobs <= 256, "edge-cases: --jobs " << o.jobs << " is out of range [1, 256]");
  CB_CHECK(std::isfinite(o.keep_below), "edge-cases: --keep-below must be a finite number");
}

}  // namespace

std::string EdgeSearchName(EdgeSearch search) { return search == EdgeSearch::kRandom ? "random" : "ce"; }

std::vector<std::string> EdgeFamilies() {
  std::vector<std::string> names;
  for (const Family& f : Families()) names.push_back(f.name);
  return names;
}

std::vector<std::string> EdgeMeasures() { return kMeasures; }

std::vector<GeneratedCase> FamilyCases(const std::string& method, uint64_t seed, const std::vector<std::string>& families) {
  const std::vector<std::string> all = EdgeFamilies();
  std::string allowed;
  for (const std::string& n : all) allowed += n + ", ";
  for (const std::string& f : families)
    CB_CHECK(std::find(all.begin(), all.end(), f) != all.end() || (f == "none" && families.size() == 1),
             "edge-cases: --families " << f << " is not a family (allowed: " << allowed << "or none alone)");
  std::vector<GeneratedCase> cases;
  for (const Family& f : Families()) {
    if (!families.empty() && std::find(families.begin(), families.end(), f.name) == families.end()) continue;
    const std::array<std::pair<const char*, FamilyParams>, 5> variants = {{
        {"base", f.base},
        {"distance", {f.changed.distance_m, f.base.offset_m, f.base.speed_mps, f.base.heading_deg}},
        {"offset", {f.base.distance_m, f.changed.offset_m, f.base.speed_mps, f.base.heading_deg}},
        {"speed", {f.base.distance_m, f.base.offset_m, f.changed.speed_mps, f.base.heading_deg}},
        {"heading", {f.base.distance_m, f.base.offset_m, f.base.speed_mps, f.changed.heading_deg}},
    }};
    for (const auto& [variant, p] : variants) {
      const std::string name = std::string(f.name) + "_" + variant;
      const std::string text = ParamsText(p);
      cases.push_back(MakeCase(f.make(p), name, f.name, text, -1,
                               std::string(f.name) + " (" + f.source + "), " + variant + ": " + text, method, seed));
    }
  }
  return cases;
}

EdgeCaseResult RunEdgeCases(const EdgeCaseOptions& options) {
  EdgeCaseOptions o = options;
  if (o.binary.empty()) o.binary = SelfBinary();
  CheckOptions(o);
  Stopwatch clock;
  // Everything that can be made before a run is made and parsed now: the families and the
  // search's first generation (uniform in both modes, so `ce` and `random` share it).
  const std::vector<GeneratedCase> family_cases = FamilyCases(o.method, o.seed, o.families);
  const std::vector<int> generations = Generations(o.budget_runs);
  CB_CHECK(!family_cases.empty() || !generations.empty(), "edge-cases: nothing to run (--budget 0 and --families none)");
  const std::string mode = EdgeSearchName(o.search);
  const auto make_generation = [&](int g, const Distribution* fit, std::vector<Draw>* draws) {
    Rng rng(StreamSeed(o.seed, "edge-cases.search." + std::to_string(g)));
    std::vector<GeneratedCase> cases;
    for (int i = 0; i < generations[g]; ++i) {
      draws->push_back(DrawFeasible(rng, fit));
      const Scene s = SceneOf(draws->back());
      const std::string name = Format("%s_%d_%02d", mode.c_str(), g, i), text = DrawText(s);
      cases.push_back(MakeCase(s, name, "search", text, g, Format("search %s, generation %d: %s", mode.c_str(), g, text.c_str()),
                               o.method, o.seed));
    }
    return cases;
  };
  std::vector<Draw> draws;
  std::vector<GeneratedCase> first = family_cases;
  if (!generations.empty()) {
    const std::vector<GeneratedCase> g0 = make_generation(0, nullptr, &draws);
    first.insert(first.end(), g0.begin(), g0.end());
  }

  PrepareOut(o);
  EdgeCaseResult r;
  r.method = o.method, r.measure = o.measure, r.search = o.search, r.budget_runs = o.budget_runs, r.seed = o.seed;
  r.keep_below = o.keep_below;
  std::vector<std::string> family_names;
  for (const GeneratedCase& c : family_cases)
    if (family_names.empty() || family_names.back() != c.family) family_names.push_back(c.family);
  WriteFileAtomic(o.out / kMarkerFile, ResultJson(r, o.out, family_names, "running").dump(2) + "\n");

  const int total = static_cast<int>(family_cases.size()) + o.budget_runs;
  int done = 0;
  std::vector<EdgeCase> all = RunCases(first, o, &done, total);
  CB_CHECK(std::any_of(all.begin(), all.end(), [](const EdgeCase& c) { return c.note.rfind("error:", 0) != 0; }),
           "edge-cases: every run failed; " << all.front().name << ": " << all.front().note);
  Distribution fit;
  for (size_t g = 0; g < generations.size(); ++g) {
    if (g > 0) {
      const Distribution* from = o.search == EdgeSearch::kCrossEntropy ? &fit : nullptr;
      const std::vector<EdgeCase> ran = RunCases(make_generation(static_cast<int>(g), from, &draws), o, &done, total);
      all.insert(all.end(), ran.begin(), ran.end());
    }
    if (o.search == EdgeSearch::kCrossEntropy)  // the search's results follow the families' in `all`
      fit = Refit(fit, Elites(draws, std::span(all).subspan(family_cases.size()), generations[0]));
  }

  r.summary = Summarise(all);
  Rank(&all);
  for (EdgeCase& c : all) {
    c.kept = c.score && *c.score < o.keep_below;
    if (c.kept) Keep(&c, o);
  }
  r.cases = std::move(all);
  r.seconds = clock.Lap() / 1000.0;
  WriteFileAtomic(o.out / "cases.csv", Csv(r, o.out));
  WriteFileAtomic(o.out / kMarkerFile, ResultJson(r, o.out, family_names, "complete").dump(2) + "\n");
  return r;
}

std::string EdgeCaseTable(const EdgeCaseResult& r) {
  size_t w_case = 4, w_family = 6;
  for (const EdgeCase& c : r.cases) w_case = std::max(w_case, c.name.size()), w_family = std::max(w_family, c.family.size());
  const std::string measure = r.measure.substr(r.measure.rfind('.') + 1);
  std::string out = Format("edge-cases: %s, %s (lower is worse), search %s, budget %d runs, seed %llu\n", r.method.c_str(),
                           r.measure.c_str(), EdgeSearchName(r.search).c_str(), r.budget_runs,
                           static_cast<unsigned long long>(r.seed));
  const int w_score = static_cast<int>(std::max<size_t>(6, measure.size()));
  out += Format("%4s  %-*s  %-*s  %-*s  %5s  %6s  %s\n", "rank", w_score, measure.c_str(), int(w_case), "case",
                int(w_family), "family", "worst", "missed", "parameters");
  int kept = 0, unscored = 0, failed = 0;
  for (size_t i = 0; i < r.cases.size(); ++i) {
    const EdgeCase& c = r.cases[i];
    kept += c.kept;
    const bool error = !c.score && c.note.rfind("error:", 0) == 0;
    unscored += !c.score && !error;
    failed += error;
    out += Format("%4zu  %-*s  %-*s  %-*s  %5s  %6s  %s%s\n", i + 1, w_score, c.score ? Format("%.3f", *c.score).c_str() : "-",
                  int(w_case), c.name.c_str(), int(w_family), c.family.c_str(),
                  c.worst_frame < 0 ? "-" : std::to_string(c.worst_frame).c_str(),
                  Format("%d/%d", c.missed_frames, kFrames).c_str(), c.parameters.c_str(),
                  c.score ? "" : ("  [" + c.note + "]").c_str());
  }
  out += Format("%d of %zu cases broke %s (%s < %g): kept in cases/ (replay: crowdbench run cases/<case>.yaml); "
                "%d with nobody to score; %d runs failed (%.0f s)\n",
                kept, r.cases.size(), r.method.c_str(), measure.c_str(), r.keep_below, unscored, failed, r.seconds);
  const EdgeSearchSummary& s = r.summary;
  if (s.lowest)
    out += Format("search %s: lowest %s %.3f (%s, search run %d of %d scored); mean of its 5 lowest %.3f; %d below 0.5\n",
                  EdgeSearchName(r.search).c_str(), measure.c_str(), *s.lowest, s.lowest_case.c_str(), s.lowest_at_run,
                  s.runs, *s.mean_lowest5, s.below_half);
  return out;
}

}  // namespace crowdbench::apps

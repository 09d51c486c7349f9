#include "crowds/crowd.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>

#include "common/error.h"
#include "common/geometry.h"
#include "crowds/body.h"
#include "crowds/navigation.h"
#include "crowds/spawner.h"

namespace crowdbench::crowds {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Agent::stop_until of an agent no event holds: before any time, warm-up times included.
constexpr double kNotStopped = -kInf;
constexpr double kDegToRad = M_PI / 180.0;
constexpr double kWaypointReach_m = 1.0;   // an intermediate waypoint counts as reached here
constexpr double kGoalReach_m = 0.5;       // the last one (a flow's goal point, a stop)
constexpr double kArrivalSlowdown_m = 0.8; // walkers slow down over the last metres of a stop
constexpr double kFluctuationPeriod_s = 0.5;
constexpr double kContactCell_m = 0.6;     // grid cell of the contact search (any size is exact)
constexpr double kPartySpacing_m = 0.15;   // gap between members placed side by side
constexpr double kPlacementGap_m = 0.05;   // free space required around a newly placed agent
constexpr double kOverlapReport_m = 1e-3;
// A wall piece is looked at from this far (m): beyond the footprint, the social force's 1.5 m
// cut-off and the spacing that slows a walker.
constexpr double kWallReach_m = 3.0;
// Collision-free speed: slower than this along its direction, an agent counts as stuck.
constexpr double kStuck_mps = 0.1;
// Grid cells the route searches of a scenario's checks may look at together.
constexpr int64_t kReadingSearchCells = 10'000'000;

Eigen::Vector2d Unit(double angle) { return {std::cos(angle), std::sin(angle)}; }
Eigen::Vector2d Right(const Eigen::Vector2d& e) { return {e.y(), -e.x()}; }
double WrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }
Eigen::Vector2d SafeNormal(const Eigen::Vector2d& d, double norm) {
  return norm > 1e-9 ? Eigen::Vector2d(d / norm) : Eigen::Vector2d(1.0, 0.0);
}

}  // namespace

std::string_view GroupEventName(GroupEvent::Type type) {
  switch (type) {
    case GroupEvent::Type::kSplit:
      return "split";
    case GroupEvent::Type::kMerge:
      return "merge";
    case GroupEvent::Type::kJoin:
      return "join";
  }
  return "unknown";
}

// ---------------------------------------------------------------------------------------------
// Regions

bool Region::Contains(const Eigen::Vector2d& p) const { return PointInPolygon(polygon_m, p); }

double Region::Area_m2() const {
  double twice = 0.0;
  for (size_t i = 0, n = polygon_m.size(); i < n; ++i) {
    const Eigen::Vector2d &a = polygon_m[i], &b = polygon_m[(i + 1) % n];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * std::abs(twice);
}

Eigen::Vector2d Region::Centroid() const {
  Eigen::Vector2d c(0, 0);
  for (const auto& p : polygon_m) c += p;
  return polygon_m.empty() ? c : Eigen::Vector2d(c / static_cast<double>(polygon_m.size()));
}

Eigen::Vector2d Region::RandomPoint(Rng& rng) const {
  Eigen::Vector2d lo = polygon_m[0], hi = polygon_m[0];
  for (const auto& p : polygon_m) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  for (int tries = 0; tries < 1000; ++tries) {
    const Eigen::Vector2d p(rng.Uniform(lo.x(), hi.x()), rng.Uniform(lo.y(), hi.y()));
    if (Contains(p)) return p;
  }
  return Centroid();
}

Region Region::Box(std::string name, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  return Region{std::move(name), {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}}};
}

double DensityControl::TargetAt(double t_s) const {
  if (schedule.empty()) return target_ppm2;
  if (t_s <= schedule.front().first) return schedule.front().second;
  for (size_t i = 1; i < schedule.size(); ++i)
    if (t_s <= schedule[i].first) {
      const auto &a = schedule[i - 1], &b = schedule[i];
      return a.second + (b.second - a.second) * (t_s - a.first) / (b.first - a.first);
    }
  return schedule.back().second;
}

// ---------------------------------------------------------------------------------------------
// Pools

std::vector<AgentSpec> FlowPoolSpecs(const FlowSpec& flow, int first_id, uint64_t seed) {
  const double total = std::accumulate(flow.kind_weights.begin(), flow.kind_weights.end(), 0.0);
  CB_CHECK(total > 0.0, "flow " << flow.name << ": kinds need a positive weight");
  Rng rng(seed);
  std::vector<AgentSpec> out;
  for (int k = 0; k < kAgentKindCount; ++k) {
    const double w = flow.kind_weights[k] / total;
    if (w <= 0.0) continue;
    const int n = std::max(1, static_cast<int>(std::lround(flow.capacity * w)));
    const KindProfile& prof = Profile(static_cast<AgentKind>(k));
    for (int i = 0; i < n; ++i) {
      AgentSpec s;
      s.id = first_id + static_cast<int>(out.size());
      s.kind = static_cast<AgentKind>(k);
      s.motion = Motion::kPool;
      s.path_m = {flow.source.Centroid()};
      s.end = PathEnd::kLeave;
      s.height_m = std::clamp(rng.Normal(prof.height_mean_m, prof.height_sd_m), prof.height_min_m,
                              prof.height_max_m);
      const KindProfile& adult = Profile(AgentKind::kPerson);
      s.second_height_m = std::clamp(rng.Normal(adult.height_mean_m, adult.height_sd_m),
                                     adult.height_min_m, adult.height_max_m);
      s.appearance = RandomAppearance(rng);
      s.second_appearance = RandomAppearance(rng);
      out.push_back(std::move(s));
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// The model

namespace {

// A party of a flow: one person, or a group of 2–6 (FlowSpec::group_share is the share of
// people in groups, so the share of parties that are groups is gs / (gs + m (1 − gs)) with m
// the mean group size).
std::vector<AgentKind> DrawParty(const FlowSpec& f, Rng& rng) {
  double wsum = 0.0, mean = 0.0;
  for (int s = 0; s < 5; ++s) wsum += f.group_size_weights[s], mean += (s + 2) * f.group_size_weights[s];
  int size = 1;
  if (wsum > 0.0 && f.group_share > 0.0) {
    mean /= wsum;
    const double gs = std::min(f.group_share, 0.999);
    const double p_group = gs / (gs + mean * (1.0 - gs));
    if (rng.Uniform() < p_group) {
      double u = rng.Uniform() * wsum;
      size = 6;
      for (int s = 0; s < 5; ++s)
        if ((u -= f.group_size_weights[s]) < 0.0) {
          size = s + 2;
          break;
        }
    }
  }
  const double total = std::accumulate(f.kind_weights.begin(), f.kind_weights.end(), 0.0);
  std::vector<AgentKind> kinds;
  for (int i = 0; i < size; ++i) {
    double u = rng.Uniform() * total;
    AgentKind kind = AgentKind::kPerson;
    for (int k = 0; k < kAgentKindCount; ++k)
      if (f.kind_weights[k] > 0.0 && (u -= f.kind_weights[k]) < 0.0) {
        kind = static_cast<AgentKind>(k);
        break;
      }
    // Standing people do not arrive through flows.
    kinds.push_back(kind == AgentKind::kStanding ? AgentKind::kPerson : kind);
  }
  return kinds;
}

double MeanPartySize(const FlowSpec& f) {
  double wsum = 0.0, mean = 0.0;
  for (int s = 0; s < 5; ++s) wsum += f.group_size_weights[s], mean += (s + 2) * f.group_size_weights[s];
  if (wsum <= 0.0 || f.group_share <= 0.0) return 1.0;
  mean /= wsum;
  const double gs = std::min(f.group_share, 0.999);
  const double p_group = gs / (gs + mean * (1.0 - gs));
  return p_group * mean + (1.0 - p_group);
}

}  // namespace

struct Crowd::Impl {
  struct Agent {
    // Read by every sub-step's sweeps over all agents (kept together: fewer cache lines).
    bool social = false;      // moved by the social force model (else scripted or parked)
    bool has_sink = false;
    bool standing = false;    // holds `anchor`
    PathEnd end = PathEnd::kStop;
    int scripted = -1;        // index into the ScriptedPaths model
    int flow = -1;            // pooled body: its flow
    uint32_t crosses = 0;  // bit d: its route passes through density region d
    uint32_t entered = 0;  // bit d: has been inside density region d since it arrived
    double v0 = 1.3;          // the speed it walks at (a group walks at its slowest member's)
    size_t waypoint = 0;
    std::vector<Eigen::Vector2d> route;
    double stop_until = kNotStopped; // stopped by an event until then (kInf: for good)
    Eigen::Vector2d anchor{0, 0};
    Eigen::Vector2d v_next{0, 0};      // collision-free speed: this sub-step's velocity
    Eigen::Vector2d step_start{0, 0};  // position at the start of the sub-step
    double bound_r = 0.3;
    std::vector<FootprintDisc> discs;
    const KindProfile* profile = nullptr;
    // Read now and then, or by one model only.
    double v0_own = 1.3;      // its own free speed
    Region sink;              // flows: leaving through here
    Eigen::Vector2d xi{0, 0}; // fluctuation, refreshed every kFluctuationPeriod_s
    Eigen::Vector2d accel{0, 0};
    Rng rng{1};
    std::array<double, 32> due_s{};  // when it should be in density region d at the latest
  };
  struct Flow {
    Rng rng{1};
    std::map<AgentKind, std::vector<int>> free;  // free pooled bodies by kind (LIFO)
    double next_arrival_s = 0.0;
    bool controlled = false;
    struct Party {
      std::vector<AgentKind> kinds;
    };
    std::vector<Party> pending;
    PlaceFailure failure = PlaceFailure::kNone;  // why the last sub-step's next party waits
  };

  CrowdConfig config;
  std::vector<Agent> agents;
  std::unique_ptr<ScriptedPaths> scripted;
  std::vector<int> scripted_agent;  // scripted index → agent index
  std::map<int, std::vector<int>> groups;  // group id → agent indices
  std::map<int, int> index_of_id;  // spec id → agent index
  std::vector<size_t> event_order;
  size_t next_event = 0;
  std::vector<Flow> flows;
  struct Control {
    double trim = 1.0;         // slow correction of the set point
    double mean_on_way = 0.0;  // running mean of persons queued or on their way
    size_t turn = 0;          // fed flow that got the last party
    double mean_count = 0.0;  // running mean of persons in the region
    double start_s = 0.0;
    DensityHoldStats stats;
  };
  std::vector<Control> control;  // per density region
  int next_arrival_id = 0;
  int next_flow_group_id = 0;
  SpatialGrid grid;
  std::vector<Eigen::Vector2d> positions;  // scratch for the grid
  double search_radius_m = 3.0;  // social force: NeighbourSearchRadius_m
  std::vector<double> reach_m;  // per agent, this step
  // Collision-free speed, this sub-step: the active agents by their slot in the grid (cell
  // order, so that neighbours lie near each other in memory). Agent i is in slot of[i] (-1:
  // inactive); slot k's world-frame discs are [disc_begin[k], disc_begin[k + 1]) of disc_c_m /
  // disc_r_m. `near`: the slots near the agent being moved (scratch).
  struct Slots {
    std::vector<int> of;
    std::vector<Eigen::Vector2d> p_m, v_mps;
    std::vector<double> bound_r_m;
    std::vector<int> disc_begin;
    std::vector<Eigen::Vector2d> disc_c_m;
    std::vector<double> disc_r_m;
  } slots;
  std::vector<int> near;
  // Project's compact copies, per agent: unit vector of the heading, velocity, whether it
  // moves, and its footprint discs ([disc_begin[i], disc_begin[i + 1]) of discs).
  struct Contacts {
    std::vector<Eigen::Vector2d> forward, v_mps;
    std::vector<double> bound_r_m;
    std::vector<char> movable;
    std::vector<int> disc_begin;
    std::vector<FootprintDisc> discs;
  } contacts;
  double max_bound_r = 0.3;
  // The robot's discs at the start and the end of the current Advance, and every obstacle
  // disc (pillars, then the robot) at the current sub-step.
  std::vector<CrowdConfig::Circle> robot_from, robot_to;
  std::vector<CrowdConfig::Circle> obstacles_now;
  // The wall pieces by floor cell: a dense grid over the pieces' extent grown by kWallReach_m,
  // each cell listing the pieces within kWallReach_m of it (none outside the grid).
  struct WallGrid {
    Eigen::Vector2d origin_m{0, 0};
    double cell_m = 1.0;
    int nx = 0, ny = 0;
    std::vector<std::vector<int>> cells;
    const std::vector<int>& Near(const Eigen::Vector2d& p) const {
      static const std::vector<int> none;
      const double fx = (p.x() - origin_m.x()) / cell_m, fy = (p.y() - origin_m.y()) / cell_m;
      if (!(fx >= 0 && fy >= 0 && fx < nx && fy < ny)) return none;
      return cells[static_cast<size_t>(fy) * nx + static_cast<size_t>(fx)];
    }
  } wall_grid;
  std::unique_ptr<Navigator> nav;  // only with walls or solids: routes through their doors
  void PlaceRobot(double fraction) {
    obstacles_now = config.obstacles;
    for (size_t k = 0; k < robot_from.size(); ++k) {
      obstacles_now.push_back({robot_from[k].center_m + fraction * (robot_to[k].center_m - robot_from[k].center_m),
                               robot_from[k].radius_m + config.robot_clearance_m});
    }
  }
};

namespace {

// World-frame discs of an agent at position p facing `forward` (the unit vector of its heading).
template <typename Fn>
void ForEachDisc(const std::vector<FootprintDisc>& discs, const Eigen::Vector2d& p,
                 const Eigen::Vector2d& forward, Fn&& fn) {
  for (const FootprintDisc& d : discs) fn(Eigen::Vector2d(p + d.forward_m * forward), d.radius_m);
}

// World-frame discs of an agent at position p and heading h.
template <typename Fn>
void ForEachDisc(const std::vector<FootprintDisc>& discs, const Eigen::Vector2d& p, double h,
                 Fn&& fn) {
  ForEachDisc(discs, p, Unit(h), fn);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Construction, step by step. A check about one entry of the inputs throws ConfigError with the
// entry's key path relative to them, by index into the vectors given: "substep_s",
// "agents[i].path_m" (i into the specs), "groups[i].agents[j]" (i into CrowdConfig::groups, not
// the group id), "events[k]", "flows[i].rate_pps", "density[i].flows[j]", … The message says what
// is wrong without the path.

Crowd::Crowd(std::vector<AgentSpec> specs, CrowdConfig config, uint64_t seed)
    : Crowd(std::move(specs), std::move(config), seed, /*simulate=*/true) {}

void Crowd::CheckInputs(std::vector<AgentSpec> specs, CrowdConfig config, uint64_t seed) {
  const Crowd checked(std::move(specs), std::move(config), seed, /*simulate=*/false);
}

Crowd::Crowd(std::vector<AgentSpec> specs, CrowdConfig config, uint64_t seed, bool simulate)
    : specs_(std::move(specs)), impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.config = std::move(config);
  CheckTimeSteps();
  SetUpWalls();
  if (const FloorPlan plan = FloorPlan::Of(m.config); plan.HasWalls())
    m.nav = std::make_unique<Navigator>(plan);
  // Reading a file (the checks alone), routing is bounded: 10 M cells take about a second.
  if (m.nav && !simulate) m.nav->LimitSearches(kReadingSearchCells);
  m.robot_from = m.robot_to = m.config.robot;
  m.PlaceRobot(0.0);
  m.next_arrival_id = m.config.first_arrival_id;
  m.next_flow_group_id = m.config.first_flow_group_id;
  SetUpAgents(seed);
  SetUpGroups();
  ScheduleEvents();
  SetUpFlows(seed);
  SetUpDensityControl();
  if (!simulate) return;
  m.search_radius_m = NeighbourSearchRadius_m();
  PrefillDensityRegions(seed);
  SettleStartingStates();
  WarmUp();
}

void Crowd::CheckTimeSteps() const {
  // The crowd section's declared ranges (substep_s, warmup_s, the social force parameters).
  config::ValidateOrThrow(impl_->config);
}

void Crowd::SetUpWalls() {
  Impl& m = *impl_;
  const std::vector<Wall>& walls = m.config.walls;
  if (walls.empty()) return;
  Eigen::Vector2d lo(kInf, kInf), hi(-kInf, -kInf);
  for (size_t k = 0; k < walls.size(); ++k) {
    const Wall& w = walls[k];
    CB_CHECK_KEY(w.a_m.allFinite() && w.b_m.allFinite() && std::abs(w.a_m.x()) <= 1e4 &&
                     std::abs(w.a_m.y()) <= 1e4 && std::abs(w.b_m.x()) <= 1e4 &&
                     std::abs(w.b_m.y()) <= 1e4,
                 "walls[" << k << "]", "a wall piece needs finite ends within 10 km");
    CB_CHECK_KEY(w.half_thickness_m >= 0.0 && w.half_thickness_m <= 10.0, "walls[" << k << "]",
                 "half_thickness_m must lie in [0, 10]");
    lo = lo.cwiseMin(w.a_m.cwiseMin(w.b_m)), hi = hi.cwiseMax(w.a_m.cwiseMax(w.b_m));
  }
  Impl::WallGrid& g = m.wall_grid;
  const double reach = kWallReach_m + 10.0;  // the thickest piece's half thickness
  g.origin_m = lo.array() - reach;
  const Eigen::Vector2d extent = (hi - lo).array() + 2.0 * reach;
  g.cell_m = std::max(1.0, extent.maxCoeff() / 512.0);  // at most 512 × 512 cells
  g.nx = static_cast<int>(std::ceil(extent.x() / g.cell_m));
  g.ny = static_cast<int>(std::ceil(extent.y() / g.cell_m));
  g.cells.assign(static_cast<size_t>(g.nx) * g.ny, {});
  for (size_t k = 0; k < walls.size(); ++k) {
    const Wall& w = walls[k];
    const double grow = kWallReach_m + w.half_thickness_m + g.cell_m;  // any point of a cell
    auto cell = [&](double v, double origin, int n) {
      return std::clamp(static_cast<int>(std::floor((v - origin) / g.cell_m)), 0, n - 1);
    };
    const Eigen::Vector2d wlo = w.a_m.cwiseMin(w.b_m).array() - grow;
    const Eigen::Vector2d whi = w.a_m.cwiseMax(w.b_m).array() + grow;
    for (int y = cell(wlo.y(), g.origin_m.y(), g.ny); y <= cell(whi.y(), g.origin_m.y(), g.ny); ++y) {
      for (int x = cell(wlo.x(), g.origin_m.x(), g.nx); x <= cell(whi.x(), g.origin_m.x(), g.nx); ++x) {
        const Eigen::Vector2d centre = g.origin_m + g.cell_m * Eigen::Vector2d(x + 0.5, y + 0.5);
        if (SegmentPointDistance(w.a_m, w.b_m, centre) <= grow)
          g.cells[static_cast<size_t>(y) * g.nx + x].push_back(static_cast<int>(k));
      }
    }
  }
}

namespace {

// The scripted agents' exact paths. A spec that ScriptedPaths refuses is named by its index
// among all specs (`scripted_agent`: scripted index → spec index); its message is kept.
std::unique_ptr<ScriptedPaths> MakeScriptedPaths(const std::vector<AgentSpec>& scripted_specs,
                                                 const std::vector<int>& scripted_agent) {
  try {
    return std::make_unique<ScriptedPaths>(scripted_specs);
  } catch (const Error&) {
    for (size_t k = 0; k < scripted_specs.size(); ++k) {
      try {
        ScriptedPaths alone({scripted_specs[k]});
      } catch (const Error& e) {
        throw ConfigError("agents[" + std::to_string(scripted_agent[k]) + "]", e.what());
      }
    }
    throw;
  }
}

std::string NoRouteText(const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  return "no route from " + config::Xy(from) + " to " + config::Xy(to) +
         " (walls or obstacles close the way)";
}

// Agent `index`'s path with every leg a wall blocks led round it, a loop's way back to its
// first point too (the loop then ends before that point, where FollowRoutes starts it again).
std::vector<Eigen::Vector2d> RouteAroundWalls(const Navigator& nav, std::vector<Eigen::Vector2d> path,
                                              bool loop, size_t index, int id) {
  const size_t n = path.size();
  if (loop && n > 1) path.push_back(path.front());
  size_t leg = 0;
  std::optional<std::vector<Eigen::Vector2d>> way = nav.Expand(path, &leg);
  CB_CHECK_KEY(way.has_value(), "agents[" << index << "].path_m[" << leg % n << "]",
               "agent " << id << ": " << NoRouteText(path[leg - 1], path[leg]));
  if (loop && n > 1) way->pop_back();
  return *way;
}

// A flow's source reaches its via points in turn and then its sink.
void CheckFlowRoute(const Navigator& nav, const FlowSpec& fs, size_t f) {
  std::set<int> reach = nav.ComponentsIn(fs.source.polygon_m);
  CB_CHECK_KEY(!reach.empty(), "flows[" << f << "].source",
               "flow " << fs.name << ": the source has no free floor (walls or obstacles cover it)");
  std::string from = "the source";
  for (size_t k = 0; k < fs.via_m.size(); ++k) {
    const int c = nav.Component(fs.via_m[k]);
    const std::string via = "via_m[" + std::to_string(k) + "] " + config::Xy(fs.via_m[k]);
    CB_CHECK_KEY(reach.count(c) > 0, "flows[" << f << "].via_m[" << k << "]",
                 "flow " << fs.name << ": no route from " << from << " to " << via
                         << " (walls or obstacles close the way)");
    reach = {c};
    from = via;
  }
  bool met = false;
  for (int c : nav.ComponentsIn(fs.sink.polygon_m)) met = met || reach.count(c) > 0;
  CB_CHECK_KEY(met, "flows[" << f << "].sink",
               "flow " << fs.name << ": no route from " << from
                       << " to the sink (walls or obstacles close the way)");
}

}  // namespace

void Crowd::SetUpAgents(uint64_t seed) {
  Impl& m = *impl_;
  std::vector<AgentSpec> scripted_specs;
  m.agents.resize(specs_.size());
  states_.resize(specs_.size());
  const uint64_t fluct_seed = StreamSeed(seed, "crowd.fluctuation");
  for (size_t i = 0; i < specs_.size(); ++i) SetUpAgent(i, fluct_seed, &scripted_specs);
  if (!scripted_specs.empty()) m.scripted = MakeScriptedPaths(scripted_specs, m.scripted_agent);
}

// Spec i's mover (scripted, social force or pooled body), footprint, fluctuation stream and
// first state.
void Crowd::SetUpAgent(size_t i, uint64_t fluct_seed, std::vector<AgentSpec>* scripted_specs) {
  Impl& m = *impl_;
  const AgentSpec& s = specs_[i];
  Impl::Agent& a = m.agents[i];
  AgentState& st = states_[i];
  m.index_of_id[s.id] = static_cast<int>(i);
  const int kind = static_cast<int>(s.kind);
  CB_CHECK_KEY(kind >= 0 && kind < kAgentKindCount, "agents[" << i << "].kind",
               "unknown agent kind " << kind);
  a.profile = &Profile(s.kind);
  a.discs = Footprint(s.kind, s.height_m);
  a.bound_r = FootprintBoundRadius(s.kind, s.height_m);
  m.max_bound_r = std::max(m.max_bound_r, a.bound_r);
  a.rng = Rng(fluct_seed ^ Mix64(static_cast<uint64_t>(s.id) + 1));
  st.id = s.id;
  st.kind = s.kind;
  CB_CHECK_KEY(!s.path_m.empty(), "agents[" << i << "].path_m",
               "agent " << s.id << ": path_m needs at least one point");
  st.p_W = s.path_m[0];
  if (s.path_m.size() > 1) {
    const Eigen::Vector2d d = s.path_m[1] - s.path_m[0];
    st.heading_rad = std::atan2(d.y(), d.x());
  } else {
    st.heading_rad = WrapAngle(s.facing_deg * M_PI / 180.0);
  }
  switch (s.motion) {
    case Motion::kScripted:
      CB_CHECK_KEY(s.end != PathEnd::kLeave, "agents[" << i << "].end",
                   "agent " << s.id << ": end: leave needs motion: social_force");
      a.scripted = static_cast<int>(scripted_specs->size());
      scripted_specs->push_back(s);
      m.scripted_agent.push_back(static_cast<int>(i));
      break;
    case Motion::kSocialForce:
      a.social = true;
      a.v0_own = a.v0 = s.speed_mps;
      a.route = m.nav ? RouteAroundWalls(*m.nav, s.path_m, s.end == PathEnd::kLoop, i, s.id)
                      : s.path_m;
      a.waypoint = s.path_m.size() > 1 ? 1 : 0;
      a.end = s.end;
      a.standing = !a.profile->walks || s.path_m.size() == 1 || s.speed_mps <= 0.0;
      a.anchor = s.path_m[0];
      if (s.start_time_s > 0.0) a.stop_until = s.start_time_s;  // waits at its start
      break;
    case Motion::kPool:
      CB_CHECK_KEY(s.pool_flow >= 0 && s.pool_flow < static_cast<int>(m.config.flows.size()),
                   "agents[" << i << "].pool_flow", "pooled body " << s.id << " serves no flow");
      a.flow = s.pool_flow;
      st.active = false;
      break;
  }
}

// Groups: members take the first member's route and walk at the slowest member's speed
// (Moussaïd et al. 2010: groups walk slower than individuals). Scripted members keep their exact
// paths (a formation drawn by hand); the group is then a label for the ground truth.
void Crowd::SetUpGroups() {
  Impl& m = *impl_;
  const CrowdConfig& c = m.config;
  for (size_t gi = 0; gi < c.groups.size(); ++gi) {
    const GroupSpec& g = c.groups[gi];
    CB_CHECK_KEY(g.id >= 0 && g.id < c.first_flow_group_id, "groups[" << gi << "].id",
                 "group " << g.id << ": ids must lie in [0, " << c.first_flow_group_id << ")");
    CB_CHECK_KEY(!m.groups.count(g.id), "groups[" << gi << "].id",
                 "group " << g.id << " is given twice");
    CB_CHECK_KEY(g.agent_ids.size() >= 2, "groups[" << gi << "].agents",
                 "group " << g.id << " needs at least two agents");
    const std::vector<int> members = EnrolGroupMembers(gi);
    m.groups[g.id] = members;
    bool any_scripted = false;
    for (int i : members) any_scripted = any_scripted || m.agents[i].scripted >= 0;
    if (any_scripted) {
      for (int i : members)
        CB_CHECK_KEY(m.agents[i].scripted >= 0, "groups[" << gi << "].agents",
                     "group " << g.id << ": mixes scripted and social_force agents");
      continue;
    }
    const Impl::Agent& lead = m.agents[members[0]];
    double v0 = kInf;
    for (int i : members) v0 = std::min(v0, m.agents[i].v0_own);
    for (int i : members) {
      Impl::Agent& a = m.agents[i];
      a.route = lead.route;
      a.waypoint = lead.waypoint;
      a.end = lead.end;
      a.v0 = v0;
    }
  }
}

std::vector<int> Crowd::EnrolGroupMembers(size_t gi) {
  Impl& m = *impl_;
  const GroupSpec& g = m.config.groups[gi];
  std::vector<int> members;
  for (size_t j = 0; j < g.agent_ids.size(); ++j) {
    const int id = g.agent_ids[j];
    auto it = m.index_of_id.find(id);
    CB_CHECK_KEY(it != m.index_of_id.end(), "groups[" << gi << "].agents[" << j << "]",
                 "group " << g.id << ": no agent has id " << id);
    const Impl::Agent& a = m.agents[it->second];
    CB_CHECK_KEY(a.scripted >= 0 || (a.social && !a.standing),
                 "groups[" << gi << "].agents[" << j << "]",
                 "group " << g.id << ": agent " << id
                          << " stands still (a group member walks: give it a path of 2+ points)");
    CB_CHECK_KEY(states_[it->second].group_id < 0, "groups[" << gi << "].agents[" << j << "]",
                 "group " << g.id << ": agent " << id << " is already in group "
                          << states_[it->second].group_id);
    states_[it->second].group_id = g.id;
    members.push_back(it->second);
  }
  return members;
}

namespace {

// The group membership (group id → member agent ids) that the events meet, replayed in time
// order, so that an event naming a group that no longer exists is refused when the crowd is
// built. Every refusal is a ConfigError about "events[k]", k the event's index in the config.
class MembershipReplay {
 public:
  struct Agent {
    bool social = false;  // moved by the social force model
    bool walks = false;   // of a kind that walks
  };
  MembershipReplay(const std::vector<GroupSpec>& groups, std::map<int, Agent> agents_by_id)
      : agents_(std::move(agents_by_id)) {
    for (const GroupSpec& g : groups) groups_[g.id] = g.agent_ids;
    next_group_ = groups_.empty() ? 0 : groups_.rbegin()->first + 1;
  }

  void Apply(size_t k, const CrowdEvent& e) {
    switch (e.type) {
      case CrowdEvent::Type::kSplit: Split(k, e); break;
      case CrowdEvent::Type::kMerge: Merge(k, e); break;
      case CrowdEvent::Type::kJoin: Join(k, e); break;
      case CrowdEvent::Type::kStop:
        CB_CHECK_KEY(e.agent_ids.size() == 1, "events[" << k << "]", "stop takes one agent");
        CheckSocial(k, e.agent_ids[0]);
        break;
    }
  }

 private:
  void CheckSocial(size_t k, int id) const {
    auto it = agents_.find(id);
    CB_CHECK_KEY(it != agents_.end() && it->second.social, "events[" << k << "]",
                 "agent " << id << " is not a social_force agent");
  }
  void CheckGroup(size_t k, const CrowdEvent& e, int g) const {
    CB_CHECK_KEY(groups_.count(g), "events[" << k << "]",
                 "group " << g << " does not exist at " << e.time_s << " s");
  }
  void Split(size_t k, const CrowdEvent& e) {
    CheckGroup(k, e, e.group);
    auto& members = groups_[e.group];
    for (size_t i = 0; i < e.agent_ids.size(); ++i) {
      const int id = e.agent_ids[i];
      CB_CHECK_KEY(std::count(members.begin(), members.end(), id), "events[" << k << "]",
                   "agent " << id << " is not in group " << e.group << " at " << e.time_s << " s");
      CB_CHECK_KEY(std::count(e.agent_ids.begin(), e.agent_ids.begin() + i, id) == 0,
                   "events[" << k << "]", "agent " << id << " is listed twice");
    }
    CB_CHECK_KEY(!e.agent_ids.empty() && e.agent_ids.size() < members.size(), "events[" << k << "]",
                 "a split must leave someone in group " << e.group);
    const int into = e.other_group >= 0 ? e.other_group : next_group_;
    CB_CHECK_KEY(!groups_.count(into), "events[" << k << "]",
                 "group " << into << " exists already");
    for (int id : e.agent_ids) members.erase(std::find(members.begin(), members.end(), id));
    groups_[into] = e.agent_ids;
    next_group_ = std::max(next_group_, into + 1);
  }
  void Merge(size_t k, const CrowdEvent& e) {
    CheckGroup(k, e, e.group);
    CheckGroup(k, e, e.other_group);
    CB_CHECK_KEY(e.group != e.other_group, "events[" << k << "]",
                 "a group cannot merge with itself");
    for (int id : groups_[e.other_group]) groups_[e.group].push_back(id);
    groups_.erase(e.other_group);
  }
  void Join(size_t k, const CrowdEvent& e) {
    CB_CHECK_KEY(e.agent_ids.size() == 1, "events[" << k << "]", "join takes one agent");
    const int id = e.agent_ids[0];
    CheckSocial(k, id);
    CB_CHECK_KEY(agents_.at(id).walks, "events[" << k << "]",
                 "agent " << id << " is of kind standing and cannot walk off with a group");
    CheckGroup(k, e, e.group);
    for (auto& [g, members] : groups_)
      members.erase(std::remove(members.begin(), members.end(), id), members.end());
    groups_[e.group].push_back(id);
  }

  std::map<int, std::vector<int>> groups_;
  std::map<int, Agent> agents_;
  int next_group_ = 0;
};

}  // namespace

// Events in time order (stable: file order breaks ties), checked against the membership they
// will meet.
void Crowd::ScheduleEvents() {
  Impl& m = *impl_;
  const CrowdConfig& c = m.config;
  m.event_order.resize(c.events.size());
  std::iota(m.event_order.begin(), m.event_order.end(), 0);
  std::stable_sort(m.event_order.begin(), m.event_order.end(),
                   [&](size_t a, size_t b) { return c.events[a].time_s < c.events[b].time_s; });
  std::map<int, MembershipReplay::Agent> agents_by_id;
  for (const auto& [id, i] : m.index_of_id)
    agents_by_id[id] = {m.agents[i].social, Profile(specs_[i].kind).walks};
  MembershipReplay replay(c.groups, std::move(agents_by_id));
  for (size_t k : m.event_order) replay.Apply(k, c.events[k]);
  for (size_t k = 0; m.nav && k < c.events.size(); ++k) {
    size_t leg = 0;
    const std::vector<Eigen::Vector2d>& route = c.events[k].route_m;
    CB_CHECK_KEY(m.nav->Expand(route, &leg).has_value(), "events[" << k << "].route_m[" << leg << "]",
                 NoRouteText(route[leg - 1], route[leg]));
  }
}

// Flows: their random streams, first arrivals and pools of bodies.
void Crowd::SetUpFlows(uint64_t seed) {
  Impl& m = *impl_;
  const CrowdConfig& c = m.config;
  m.flows.resize(c.flows.size());
  for (size_t f = 0; f < c.flows.size(); ++f) {
    const FlowSpec& fs = c.flows[f];
    CB_CHECK_KEY(fs.source.polygon_m.size() >= 3, "flows[" << f << "].source",
                 "flow " << fs.name << ": source and sink need 3+ vertices");
    CB_CHECK_KEY(fs.sink.polygon_m.size() >= 3, "flows[" << f << "].sink",
                 "flow " << fs.name << ": source and sink need 3+ vertices");
    CB_CHECK_KEY(fs.rate_pps >= 0.0, "flows[" << f << "].rate_pps",
                 "flow " << fs.name << ": rate_pps must be >= 0");
    if (m.nav) CheckFlowRoute(*m.nav, fs, f);
    m.flows[f].rng = Rng(StreamSeed(seed, "crowd.flow." + fs.name));
    m.flows[f].next_arrival_s = fs.start_s > 0.0 ? fs.start_s : -c.warmup_s;
  }
  for (int i = static_cast<int>(specs_.size()) - 1; i >= 0; --i)
    if (m.agents[i].flow >= 0) m.flows[m.agents[i].flow].free[specs_[i].kind].push_back(i);
}

// Density regions: the flows each one feeds, and its controller's starting state.
void Crowd::SetUpDensityControl() {
  Impl& m = *impl_;
  const CrowdConfig& c = m.config;
  CB_CHECK_KEY(c.density.size() <= 32, "density", "at most 32 density regions");
  for (size_t d = 0; d < c.density.size(); ++d) {
    const DensityControl& dc = c.density[d];
    CB_CHECK_KEY(dc.region.polygon_m.size() >= 3 && dc.region.Area_m2() > 0.0,
                 "density[" << d << "].region",
                 "density region " << dc.region.name << " has no area");
    CB_CHECK_KEY(!dc.flows.empty(), "density[" << d << "].flows",
                 "density region " << dc.region.name << " names no flows");
    for (size_t j = 0; j < dc.flows.size(); ++j) {
      const std::string& name = dc.flows[j];
      auto it = std::find_if(c.flows.begin(), c.flows.end(),
                             [&](const FlowSpec& f) { return f.name == name; });
      CB_CHECK_KEY(it != c.flows.end(), "density[" << d << "].flows[" << j << "]",
                   "density region " << dc.region.name << ": no flow " << name);
      m.flows[it - c.flows.begin()].controlled = true;
    }
  }
  m.control.resize(c.density.size());
  for (size_t d = 0; d < c.density.size(); ++d) {
    m.control[d].start_s = -c.warmup_s;
    // The running mean starts at the target (the region is prefilled to it, or will be).
    m.control[d].mean_count = c.density[d].TargetAt(-c.warmup_s) * c.density[d].region.Area_m2();
  }
}

// Beyond this the elliptical potential is below potential_cutoff·V⁰: b ≥ b_cut needs
// |r| ≥ (|y| + sqrt(4 b_cut² + |y|²)) / 2 with |y| = v_max Δt (HM95 eq. 4).
// (The collision-free speed model gathers each agent's neighbours with its own reach instead:
// GatherNear.)
double Crowd::NeighbourSearchRadius_m() const {
  const SocialForceParams& sf = impl_->config.social_force;
  double v_max = 0.0;
  for (const AgentSpec& s : specs_)
    v_max = std::max(v_max, std::max(s.speed_mps, Profile(s.kind).speed_max_mps));
  v_max *= sf.max_speed_factor;
  const double b_cut = -sf.agent_range_m * std::log(sf.potential_cutoff);
  const double y = v_max * sf.step_time_s;
  return 0.5 * (y + std::sqrt(4.0 * b_cut * b_cut + y * y)) + 2.0 * impl_->max_bound_r;
}

void Crowd::PrefillDensityRegions(uint64_t seed) {
  const CrowdConfig& c = impl_->config;
  for (size_t d = 0; d < c.density.size(); ++d) {
    const DensityControl& dc = c.density[d];
    if (!dc.prefill) continue;
    Rng rng(StreamSeed(seed, "crowd.prefill." + dc.region.name));
    int failures = 0, turn = 0;
    while (Density(dc.region) < dc.TargetAt(0.0) && failures < 2000) {
      const int f = static_cast<int>(
          std::find_if(c.flows.begin(), c.flows.end(),
                       [&](const FlowSpec& fl) { return fl.name == dc.flows[turn % dc.flows.size()]; }) -
          c.flows.begin());
      ++turn;
      // Prefill parties are drawn like the flow's arrivals.
      // A party that finds no room is tried again as one person (a line of six needs a gap
      // three metres wide).
      const std::vector<AgentKind> party = DrawParty(c.flows[f], rng);
      if (!PlaceParty(f, party, &dc.region, rng) && !PlaceParty(f, {party[0]}, &dc.region, rng))
        ++failures;
    }
  }
}

// The states at t = 0: scripted agents where their paths start; agents placed overlapping (a
// crowded file, a dense spawn) pushed apart. Routes keep their first points, the anchors of
// standing agents move with them.
void Crowd::SettleStartingStates() {
  Impl& m = *impl_;
  for (size_t i = 0; i < states_.size(); ++i) {
    if (m.agents[i].scripted >= 0) {
      const AgentState& s = m.scripted->states()[m.agents[i].scripted];
      const int group = states_[i].group_id;
      states_[i] = s;
      states_[i].group_id = group;
    }
    states_[i].gait_phase_rad = 0.0;
  }
  for (int sweep = 0; sweep < 20 && Overlap().pairs > 0; ++sweep) Project(/*settle=*/true);
  for (size_t i = 0; i < states_.size(); ++i)
    if (m.agents[i].standing && m.agents[i].social) m.agents[i].anchor = states_[i].p_W;
}

// The crowd simulated for warmup_s before the first frame, its clock then set back to 0.
void Crowd::WarmUp() {
  const double warmup_s = impl_->config.warmup_s;
  if (warmup_s <= 0.0) return;
  time_s_ = -warmup_s;
  Advance(warmup_s);
  time_s_ = 0.0;
}

Crowd::~Crowd() = default;

void Crowd::Advance(double dt_s) {
  CB_CHECK(dt_s > 0.0, "Crowd::Advance: dt_s must be > 0");
  const int n = static_cast<int>(std::ceil(dt_s / impl_->config.substep_s - 1e-9));
  const double h = dt_s / n;
  const double start = time_s_;
  for (int k = 1; k <= n; ++k) {
    time_s_ = start + k * h;
    impl_->PlaceRobot(static_cast<double>(k) / n);
    Substep(h);
  }
  time_s_ = start + dt_s;
  impl_->robot_from = impl_->robot_to;
}

void Crowd::MoveRobot(std::vector<CrowdConfig::Circle> to) {
  CB_CHECK(to.size() == impl_->robot_from.size(), "Crowd::MoveRobot: the robot has "
                                                     << impl_->robot_from.size() << " discs, not "
                                                     << to.size());
  impl_->robot_to = std::move(to);
}

void Crowd::Substep(double h) {
  RunEvents();
  RunFlows(h);
  if (impl_->scripted && time_s_ > 1e-12) {
    impl_->scripted->Advance(std::min(h, time_s_));
    for (size_t k = 0; k < impl_->scripted_agent.size(); ++k) {
      AgentState& st = states_[impl_->scripted_agent[k]];
      const int group = st.group_id;
      st = impl_->scripted->states()[k];
      st.odometer_m = ScriptedPaths::WalkedDistance(specs_[impl_->scripted_agent[k]], kInf, time_s_);
      st.group_id = group;
    }
  }
  Integrate(h);
  Project();
  FollowRoutes();
}


// ---------------------------------------------------------------------------------------------
// Groups and events

void Crowd::SetGroup(int index, int group_id) {
  Impl& m = *impl_;
  const int old = states_[index].group_id;
  if (old == group_id) return;
  if (old >= 0) {
    auto& members = m.groups[old];
    members.erase(std::remove(members.begin(), members.end(), index), members.end());
    if (members.empty()) m.groups.erase(old);
  }
  states_[index].group_id = group_id;
  if (group_id >= 0) {
    auto& members = m.groups[group_id];
    members.push_back(index);
    std::sort(members.begin(), members.end());
  }
}

namespace {

int IndexOfId(const std::vector<AgentState>& states, int id) {
  for (size_t i = 0; i < states.size(); ++i)
    if (states[i].id == id) return static_cast<int>(i);
  return -1;
}

}  // namespace

void Crowd::RunEvents() {
  Impl& m = *impl_;
  const CrowdConfig& c = m.config;
  // A member that joins a group takes its route and the group walks at its slowest pace.
  auto adopt = [&](int group_id) {
    auto it = m.groups.find(group_id);
    if (it == m.groups.end()) return;
    const std::vector<int>& members = it->second;
    double v0 = kInf;
    for (int i : members) v0 = std::min(v0, m.agents[i].v0_own);
    const Impl::Agent lead = m.agents[members[0]];
    for (int i : members) {
      Impl::Agent& a = m.agents[i];
      a.v0 = v0;
      if (&a == &m.agents[members[0]]) continue;
      a.route = lead.route;
      a.waypoint = lead.waypoint;
      a.end = lead.end;
      a.sink = lead.sink;
      a.has_sink = lead.has_sink;
    }
  };
  while (m.next_event < m.event_order.size() &&
         c.events[m.event_order[m.next_event]].time_s <= time_s_ + 1e-9) {
    const CrowdEvent& e = c.events[m.event_order[m.next_event++]];
    GroupEvent ge;
    ge.time_s = e.time_s;  // as scheduled (it took effect at the first sub-step at or after it)
    switch (e.type) {
      case CrowdEvent::Type::kSplit: {
        int into = e.other_group;
        if (into < 0) into = m.groups.empty() ? 0 : std::max(m.groups.rbegin()->first + 1, 0);
        std::vector<int> leaving;
        for (int id : e.agent_ids) leaving.push_back(IndexOfId(states_, id));
        for (int i : leaving) {
          SetGroup(i, into);
          ge.agent_ids.push_back(states_[i].id);
        }
        if (!e.route_m.empty()) {
          Impl::Agent& lead = m.agents[leaving[0]];
          lead.route = e.route_m;
          lead.route.insert(lead.route.begin(), states_[leaving[0]].p_W);
          if (m.nav) {  // from where it stands now (each leg of route_m was checked)
            if (auto way = m.nav->Expand(lead.route)) lead.route = std::move(*way);
          }
          lead.waypoint = 1;
          lead.has_sink = false;  // the new route's end (its `end` kept) replaces a flow's sink
        }
        for (int i : leaving) m.agents[i].v0 = m.agents[i].v0_own;
        adopt(into);
        adopt(e.group);
        ge.type = GroupEvent::Type::kSplit;
        ge.from_groups = {e.group};
        ge.into_groups = {e.group, into};
        break;
      }
      case CrowdEvent::Type::kMerge: {
        const std::vector<int> absorbed = m.groups[e.other_group];
        for (int i : absorbed) {
          SetGroup(i, e.group);
          ge.agent_ids.push_back(states_[i].id);
        }
        adopt(e.group);
        ge.type = GroupEvent::Type::kMerge;
        ge.from_groups = {e.group, e.other_group};
        ge.into_groups = {e.group};
        break;
      }
      case CrowdEvent::Type::kJoin: {
        const int i = IndexOfId(states_, e.agent_ids[0]);
        // Someone waiting (a one-point path) walks off with the group.
        Impl::Agent& joiner = m.agents[i];
        joiner.standing = false;
        joiner.stop_until = kNotStopped;
        if (joiner.v0_own <= 0.0) joiner.v0_own = joiner.profile->speed_mean_mps;
        ge.from_groups = {states_[i].group_id};
        SetGroup(i, e.group);
        adopt(e.group);
        ge.type = GroupEvent::Type::kJoin;
        ge.into_groups = {e.group};
        ge.agent_ids = {e.agent_ids[0]};
        break;
      }
      case CrowdEvent::Type::kStop: {
        const int i = IndexOfId(states_, e.agent_ids[0]);
        m.agents[i].stop_until = e.duration_s > 0.0 ? time_s_ + e.duration_s : kInf;
        // It comes to rest where the relaxation takes it: about v τ further on.
        m.agents[i].anchor = states_[i].p_W + states_[i].v_W * m.config.social_force.relaxation_time_s;
        continue;  // not a group event
      }
    }
    group_events_.push_back(std::move(ge));
  }
}

// ---------------------------------------------------------------------------------------------
// Flows

void Crowd::Deactivate(int index) {
  Impl& m = *impl_;
  SetGroup(index, -1);
  AgentState& st = states_[index];
  st.active = false;
  st.v_W.setZero();
  st.speed_mps = 0.0;
  Impl::Agent& a = m.agents[index];
  a.social = false;
  if (a.flow >= 0) m.flows[a.flow].free[specs_[index].kind].push_back(index);
}

bool Crowd::PlaceParty(int flow, const std::vector<AgentKind>& kinds, const Region* inside,
                       Rng& rng, PlaceFailure* why) {
  if (why) *why = PlaceFailure::kNoBody;
  Impl& m = *impl_;
  const FlowSpec& fs = m.config.flows[flow];
  Impl::Flow& fl = m.flows[flow];
  // Bodies: the most recently freed of each kind. A member whose kind has no free body comes
  // as a pedestrian instead (a rare kind's few bodies would otherwise hold up the queue).
  std::vector<int> bodies;
  {
    std::map<AgentKind, size_t> taken;
    for (AgentKind k : kinds) {
      if (fl.free[k].size() <= taken[k]) k = AgentKind::kPerson;
      const auto& list = fl.free[k];
      if (list.size() <= taken[k]) return false;
      bodies.push_back(list[list.size() - 1 - taken[k]++]);
    }
  }
  if (why) *why = PlaceFailure::kNoRoom;
  const Region& area = inside ? *inside : fs.source;
  Eigen::Vector2d goal = fs.sink.RandomPoint(rng);
  for (int tries = 0; m.nav && tries < 20 && !m.nav->plan().DiscClear(goal, kSightHalfWidth_m); ++tries)
    goal = fs.sink.RandomPoint(rng);  // not inside a wall or an obstacle
  // Members side by side across the walking direction.
  for (int tries = 0; tries < 20; ++tries) {
    const Eigen::Vector2d centre = area.RandomPoint(rng);
    const Eigen::Vector2d first = fs.via_m.empty() || inside ? goal : fs.via_m[0];
    const Eigen::Vector2d dir = SafeNormal(first - centre, (first - centre).norm());
    const double heading = std::atan2(dir.y(), dir.x());
    std::vector<double> offsets;
    double width = 0.0;
    for (int b : bodies) {
      const double w = 2.0 * Footprint(specs_[b].kind, specs_[b].height_m).front().radius_m;
      offsets.push_back(width + 0.5 * w);
      width += w + kPartySpacing_m;
    }
    width -= kPartySpacing_m;
    std::vector<Eigen::Vector2d> where;
    bool free = true;
    for (size_t k = 0; k < bodies.size() && free; ++k) {
      const Eigen::Vector2d p = centre + Right(dir) * (offsets[k] - 0.5 * width);
      where.push_back(p);
      ForEachDisc(m.agents[bodies[k]].discs, p, heading, [&](const Eigen::Vector2d& q, double r) {
        if ((q.array() - r < m.config.walkable_min_m.array()).any() ||
            (q.array() + r > m.config.walkable_max_m.array()).any())
          free = false;
        for (const auto& o : m.obstacles_now)
          if ((q - o.center_m).norm() < o.radius_m + r + kPlacementGap_m) free = false;
        if (m.nav && !m.nav->plan().DiscClear(q, r, kPlacementGap_m)) free = false;
        for (size_t j = 0; j < states_.size() && free; ++j) {
          if (!states_[j].active || (states_[j].p_W - q).norm() > r + m.agents[j].bound_r + 0.5)
            continue;
          ForEachDisc(m.agents[j].discs, states_[j].p_W, states_[j].heading_rad,
                      [&](const Eigen::Vector2d& qj, double rj) {
                        if ((qj - q).norm() < r + rj + kPlacementGap_m) free = false;
                      });
        }
      });
    }
    // Each member's route: through the via points to the goal, led round the walls.
    std::vector<std::vector<Eigen::Vector2d>> routes;
    for (size_t k = 0; k < bodies.size() && free; ++k) {
      std::vector<Eigen::Vector2d> route{where[k]};
      if (!inside) route.insert(route.end(), fs.via_m.begin(), fs.via_m.end());
      route.push_back(goal);
      if (m.nav) {
        std::optional<std::vector<Eigen::Vector2d>> way = m.nav->Expand(route);
        free = way.has_value();
        if (free) route = std::move(*way);
      }
      routes.push_back(std::move(route));
    }
    if (!free) continue;
    const int group = bodies.size() > 1 ? m.next_flow_group_id++ : -1;
    double v0 = kInf;
    std::vector<double> own;
    for (int b : bodies) {
      const KindProfile& prof = Profile(specs_[b].kind);
      own.push_back(std::clamp(rng.Normal(prof.speed_mean_mps, prof.speed_sd_mps),
                               prof.speed_min_mps, prof.speed_max_mps));
      v0 = std::min(v0, own.back());
    }
    for (size_t k = 0; k < bodies.size(); ++k) {
      const int b = bodies[k];
      auto& list = fl.free[specs_[b].kind];
      list.erase(std::find(list.begin(), list.end(), b));
      Impl::Agent& a = m.agents[b];
      a.social = true;
      a.standing = false;
      a.stop_until = kNotStopped;
      a.v0_own = own[k];
      a.v0 = bodies.size() > 1 ? v0 : own[k];
      a.route = std::move(routes[k]);
      a.waypoint = 1;
      a.end = PathEnd::kLeave;
      a.sink = fs.sink;
      a.has_sink = true;
      a.entered = 0;
      a.crosses = 0;
      for (size_t d = 0; d < m.config.density.size() && d < 32; ++d)
        for (size_t w = 1; w < a.route.size() && !(a.crosses >> d & 1u); ++w) {
          const Eigen::Vector2d seg = a.route[w] - a.route[w - 1];
          const int samples = 1 + static_cast<int>(seg.norm() / 0.25);
          for (int k = 0; k <= samples && !(a.crosses >> d & 1u); ++k) {
            const Eigen::Vector2d q = a.route[w - 1] + seg * (double(k) / samples);
            if (!m.config.density[d].region.Contains(q)) continue;
            a.crosses |= 1u << d;
            // Due at 1.5 × the walk to the first point inside at its speed, + 3 s.
            double walk = (q - a.route[w - 1]).norm();
            for (size_t v = 1; v < w; ++v) walk += (a.route[v] - a.route[v - 1]).norm();
            a.due_s[d] = time_s_ + 1.5 * walk / std::max(a.v0, 0.3) + 3.0;
          }
        }
      AgentState& st = states_[b];
      st = AgentState{};
      st.id = m.next_arrival_id++;
      st.kind = specs_[b].kind;
      st.active = true;
      st.p_W = where[k];
      st.heading_rad = heading;
      st.v_W = dir * a.v0;
      st.speed_mps = a.v0;
      if (group >= 0) SetGroup(b, group);
    }
    if (why) *why = PlaceFailure::kNone;
    return true;
  }
  return false;
}

void Crowd::RunFlows(double h) {
  Impl& m = *impl_;
  const CrowdConfig& c = m.config;
  // Poisson arrivals of parties for flows that no density controller drives.
  for (size_t f = 0; f < c.flows.size(); ++f) {
    Impl::Flow& fl = m.flows[f];
    const FlowSpec& fs = c.flows[f];
    if (fl.controlled || fs.rate_pps <= 0.0) continue;
    const double party_rate = fs.rate_pps / MeanPartySize(fs);
    while (fl.next_arrival_s <= time_s_ && fl.next_arrival_s <= fs.stop_s) {
      fl.pending.push_back({DrawParty(fs, fl.rng)});
      fl.next_arrival_s += -std::log(1.0 - fl.rng.Uniform()) / party_rate;
    }
  }
  // Density control (per region):
  //  - parties are released while n + q + u < N', n the persons in the region, q those queued
  //    at the fed flows' sources and u those walking towards it (released by a fed flow, route
  //    through the region, not in it yet, not overdue) — the people on their way predict the
  //    count, so releases do not come in waves;
  //  - the set point: in steady state a person spends T_w on the way and T_r inside, so the
  //    pipeline holds n + u = r (T_w + T_r) and n = N needs N' = N (1 + ū / n̄), with ū and n̄
  //    running means (5 s) of q + u and n (the ratio capped at 4); a slow trim g (dg/dt = g ln(N / n̄) / τ, τ = 30 s,
  //    g within [0.5, 2]) takes out what the estimate misses: N' = g N (1 + ū / n̄).
  // Each fed flow keeps at most kMaxWaiting persons queued.
  constexpr double kMaxWaiting = 8.0;
  constexpr double kMeanWindow_s = 5.0;
  constexpr double kAdaptation_s = 30.0;
  for (size_t d = 0; d < c.density.size(); ++d) {
    const DensityControl& dc = c.density[d];
    Impl::Control& ctl = m.control[d];
    std::vector<int> fed;
    for (const std::string& name : dc.flows)
      for (size_t f = 0; f < c.flows.size(); ++f)
        if (c.flows[f].name == name) fed.push_back(static_cast<int>(f));
    const double area = dc.region.Area_m2();
    const double target = dc.TargetAt(time_s_) * area;
    const double now = Density(dc.region) * area;
    const double window = std::min(1.0, h / kMeanWindow_s);
    ctl.mean_count += (now - ctl.mean_count) * window;  // starts at the first target
    if (time_s_ > ctl.start_s + kMeanWindow_s)
      ctl.trim *= std::exp(std::log(std::max(target, 0.5) / std::max(ctl.mean_count, 0.5)) *
                           h / kAdaptation_s);
    ctl.trim = std::clamp(ctl.trim, 0.5, 2.0);
    auto waiting = [&](int f) {  // persons queued at flow f's source
      double persons = 0.0;
      for (const auto& p : m.flows[f].pending)
        for (AgentKind k : p.kinds) persons += Profile(k).persons;
      return persons;
    };
    double queued = 0.0, upstream = 0.0;
    for (int f : fed) queued += waiting(f);
    for (size_t i = 0; i < states_.size(); ++i) {
      const Impl::Agent& a = m.agents[i];
      // … and is not overdue: deflected from its route, it may never come.
      if (states_[i].active && a.flow >= 0 && (a.crosses >> d & 1u) && !(a.entered >> d & 1u) &&
          time_s_ < a.due_s[d] && std::find(fed.begin(), fed.end(), a.flow) != fed.end())
        upstream += Profile(states_[i].kind).persons;
    }
    ctl.mean_on_way += (queued + upstream - ctl.mean_on_way) * window;
    const double set_point =
        ctl.trim * target * (1.0 + std::min(ctl.mean_on_way / std::max(ctl.mean_count, 1.0), 4.0));
    double missing = set_point - now - (queued + upstream);
    const bool wanting = missing > 0.0;
    bool queues_full = false;
    while (missing > 0.0) {
      // The flow with the fewest persons waiting gets the next party; ties go round in turn.
      int best = -1;
      double best_waiting = kMaxWaiting;
      for (size_t k = 0; k < fed.size(); ++k) {
        const int f = fed[(ctl.turn + 1 + k) % fed.size()];
        if ((c.flows[f].start_s > 0.0 && time_s_ < c.flows[f].start_s) || time_s_ > c.flows[f].stop_s)
          continue;
        if (waiting(f) < best_waiting) best = f, best_waiting = waiting(f);
      }
      if (best < 0) {
        queues_full = true;
        break;
      }
      ctl.turn = std::find(fed.begin(), fed.end(), best) - fed.begin();
      m.flows[best].pending.push_back({DrawParty(c.flows[best], m.flows[best].rng)});
      for (AgentKind k : m.flows[best].pending.back().kinds)
        missing -= Profile(k).persons;
    }
    if (time_s_ > 0.0) {
      ++ctl.stats.substeps;
      ctl.stats.queues_full += queues_full;
      ctl.stats.no_body += wanting && std::any_of(fed.begin(), fed.end(), [&](int f) {
        return m.flows[f].failure == PlaceFailure::kNoBody;
      });
      ctl.stats.no_room += wanting && std::any_of(fed.begin(), fed.end(), [&](int f) {
        return m.flows[f].failure == PlaceFailure::kNoRoom;
      });
    }
  }
  // Waiting parties enter as soon as there is room at the source (first come, first served).
  (void)h;
  for (size_t f = 0; f < c.flows.size(); ++f) {
    Impl::Flow& fl = m.flows[f];
    fl.failure = PlaceFailure::kNone;
    while (!fl.pending.empty() &&
           PlaceParty(static_cast<int>(f), fl.pending.front().kinds, nullptr, fl.rng, &fl.failure))
      fl.pending.erase(fl.pending.begin());
  }
}

// ---------------------------------------------------------------------------------------------
// Social forces

void Crowd::Integrate(double h) {
  Impl& m = *impl_;
  if (m.config.model == CrowdModel::kCollisionFreeSpeed) return IntegrateCollisionFreeSpeed(h);
  const SocialForceParams& sf = m.config.social_force;
  const size_t n = states_.size();
  IndexNeighbours();
  const double cos_view = std::cos(0.5 * sf.view_angle_deg * kDegToRad);
  const double half_vision = sf.group_vision_deg * kDegToRad;
  const int fluct_slot = static_cast<int>(std::floor(time_s_ / kFluctuationPeriod_s));
  const int fluct_prev = static_cast<int>(std::floor((time_s_ - h) / kFluctuationPeriod_s));
  const bool fresh_fluctuation = fluct_slot != fluct_prev || substeps_done_ == 0;
  for (size_t i = 0; i < n; ++i) {
    Impl::Agent& a = m.agents[i];
    a.accel.setZero();
    if (a.social && states_[i].active)
      a.accel = Acceleration_mps2(i, cos_view, half_vision, fresh_fluctuation);
  }
  for (size_t i = 0; i < n; ++i) {
    if (!m.agents[i].social || !states_[i].active) continue;
    StepVelocityAndPosition(i, h);
    TurnHeading(i, h);
  }
  ++substeps_done_;
  last_h_ = h;
}

// ---------------------------------------------------------------------------------------------
// The collision-free speed model (collision_free_speed.h)

void Crowd::IntegrateCollisionFreeSpeed(double h) {
  Impl& m = *impl_;
  const size_t n = states_.size();
  IndexNeighbours();
  const double half_vision = m.config.social_force.group_vision_deg * kDegToRad;
  for (size_t i = 0; i < n; ++i) {
    Impl::Agent& a = m.agents[i];
    a.v_next.setZero();
    if (a.social && states_[i].active) a.v_next = CollisionFreeVelocity_mps(i, h, half_vision);
  }
  for (size_t i = 0; i < n; ++i) {
    Impl::Agent& a = m.agents[i];
    AgentState& st = states_[i];
    if (!a.social || !st.active) continue;
    st.v_W = a.v_next;
    a.step_start = st.p_W;
    st.p_W += st.v_W * h;
    TurnHeading(i, h);
  }
  ++substeps_done_;
  last_h_ = h;
}

// dx/dt = V(s) e (eqs. 1–3). A group member's wish is the steady state of Moussaïd's terms
// under the driving term (dv/dt = 0): v⁰ e₀ / (1 + τ β₁ α) + τ f_pull.
Eigen::Vector2d Crowd::CollisionFreeVelocity_mps(size_t i, double h, double half_vision) {
  const Impl& m = *impl_;
  const CollisionFreeSpeedParams& p = m.config.collision_free_speed;
  const AgentState& st = states_[i];
  const bool holding = Holding(i);
  Eigen::Vector2d wish = DesiredVelocity_mps(i, holding);
  if (st.group_id >= 0 && !holding && wish.norm() > 1e-9) {
    const SocialForceParams& sf = m.config.social_force;
    const GroupTerms g = GroupTermsOf(i, wish.normalized(), half_vision);
    const double tau = sf.relaxation_time_s;
    wish = wish / (1.0 + tau * sf.group_gaze * g.gaze_turn_rad) + tau * g.pull_mps2;
    const double cap = sf.max_speed_factor * m.agents[i].v0;
    if (wish.norm() > cap) wish *= cap / wish.norm();
  }
  const double desired = wish.norm();
  if (desired < 1e-9) return Eigen::Vector2d(0, 0);
  const Eigen::Vector2d e0 = wish / desired;
  // Nobody whose bounding disc is farther than this changes e (eq. 2's range) or V (a spacing
  // beyond desired · T gives the desired speed).
  GatherNear(i, std::max(p.interaction_range_m, desired * p.time_gap_s), &impl_->near);
  const std::vector<int>& near = impl_->near;
  Eigen::Vector2d e = holding ? e0 : CollisionFreeDirection(i, e0, near);
  double speed = OptimalSpeed_mps(Spacing_m(i, e, near), desired, p.time_gap_s, p.braking_mps2);
  // Bench addition: turned by the repulsion into someone (eq. 2 alone can point e at a
  // neighbour while the way to the goal is free), it takes the way to the goal instead.
  if (speed < kStuck_mps && e != e0) {
    const double straight = OptimalSpeed_mps(Spacing_m(i, e0, near), desired, p.time_gap_s, p.braking_mps2);
    if (straight > speed) e = e0, speed = straight;
  }
  speed = std::min(speed, st.v_W.norm() + p.acceleration_mps2 * h);
  return e * speed;
}

// Eq. 2 with every neighbour within interaction_range_m (footprint gap) and every wall, plus
// the passing side. A wall or pillar the agent already touches also takes the part of e that
// heads into it (it slides along instead of standing still against it).
Eigen::Vector2d Crowd::CollisionFreeDirection(size_t i, const Eigen::Vector2d& e0,
                                              const std::vector<int>& near) const {
  const Impl& m = *impl_;
  const CollisionFreeSpeedParams& p = m.config.collision_free_speed;
  const AgentState& st = states_[i];
  Eigen::Vector2d e = e0;
  for (int k : near) {
    double gap = kInf;
    Eigen::Vector2d away(1, 0);
    ForEachDiscPair(i, k, [&](const Eigen::Vector2d& qi, double ri, const Eigen::Vector2d& qj, double rj) {
      const Eigen::Vector2d d = qi - qj;
      const double g = d.norm() - ri - rj;
      if (g < gap) gap = g, away = d;
    });
    if (gap > p.interaction_range_m) continue;
    const Eigen::Vector2d n_ij = SafeNormal(away, away.norm());
    const double push = p.agent_strength * std::exp(-gap / p.agent_range_m);
    e += push * n_ij;
    if (-n_ij.dot(e0) > 0.7 && (m.slots.v_mps[k] - st.v_W).dot(n_ij) > 0.0)
      e += p.keep_right * push * Right(e0);
  }
  std::vector<Eigen::Vector2d> touching;
  ForEachSubstepDisc(i, [&](const Eigen::Vector2d& q, double r) {
    ForEachObstacleNear(q, r, [&](const Eigen::Vector2d& normal, double gap) {
      if (gap > p.interaction_range_m) return;
      e += p.wall_strength * std::exp(-gap / p.wall_range_m) * normal;
      if (gap < 0.02) touching.push_back(normal);
    });
  });
  for (const Eigen::Vector2d& normal : touching) {
    const double into = e.dot(normal);
    if (into < 0.0) e -= into * normal;
  }
  const double norm = e.norm();
  return norm > 1e-9 ? Eigen::Vector2d(e / norm) : e0;
}

double Crowd::Spacing_m(size_t i, const Eigen::Vector2d& e, const std::vector<int>& near) const {
  const Impl& m = *impl_;
  const CrowdConfig& c = m.config;
  double s = kInf;
  const double share = c.collision_free_speed.lateral_share;
  for (int k : near) {
    ForEachDiscPair(i, k, [&](const Eigen::Vector2d& qi, double ri, const Eigen::Vector2d& qj, double rj) {
      const double whole = DistanceToDisc_m(qi, ri, e, qj, rj);
      if (whole >= s) return;  // the narrowed outline lies inside the disc: no nearer either
      const double narrowed = share < 1.0 ? DistanceToDisc_m(qi, ri, e, qj, rj, share) : whole;
      s = narrowed == whole || !c.collision_free_speed.pass_needs_room || RoomToPass(ri, e, qj, rj)
              ? std::min(s, narrowed)
              : whole;
    });
  }
  ForEachSubstepDisc(i, [&](const Eigen::Vector2d& q, double r) { s = std::min(s, FreeDistance_m(q, r, e)); });
  return s;
}

// Whether a walker of radius ri could get past the disc (qj, rj) at all: the passage there,
// wall to wall across e, is wide enough for the two abreast (2 ri + 2 rj).
bool Crowd::RoomToPass(double ri, const Eigen::Vector2d& e, const Eigen::Vector2d& qj,
                       double rj) const {
  const Eigen::Vector2d across(-e.y(), e.x());
  const double abreast_m = 2.0 * (ri + rj);
  return FreeDistance_m(qj, 0.0, across) + FreeDistance_m(qj, 0.0, -across) >= abreast_m;
}

// How far a disc of radius r at q can move along the unit vector dir before it touches the
// hall's walls, a wall piece, a pillar or the robot.
double Crowd::FreeDistance_m(const Eigen::Vector2d& q, double r, const Eigen::Vector2d& dir) const {
  const Impl& m = *impl_;
  const CrowdConfig& c = m.config;
  double d = DistanceToBoxWalls_m(q, r, dir, c.walkable_min_m, c.walkable_max_m);
  for (const auto& o : m.obstacles_now) d = std::min(d, DistanceToDisc_m(q, r, dir, o.center_m, o.radius_m));
  for (int k : m.wall_grid.Near(q)) {
    const Wall& w = c.walls[k];
    d = std::min(d, DistanceToWall_m(q, r, dir, w.a_m, w.b_m, w.half_thickness_m));
  }
  return d;
}

// The slots of the active agents other than i whose bounding disc comes within reach_m of
// i's, in the grid's order (so the sums over them are the same on every run).
void Crowd::GatherNear(size_t i, double reach_m, std::vector<int>* near) const {
  const Impl& m = *impl_;
  const Impl::Slots& sl = m.slots;
  const int own = sl.of[i];
  const Eigen::Vector2d& p = sl.p_m[own];
  const double bound = sl.bound_r_m[own] + reach_m;
  near->clear();
  m.grid.ForEachCandidateSlot(p, bound + m.max_bound_r, [&](int k) {
    const double r = bound + sl.bound_r_m[k];
    if (k != own && (sl.p_m[k] - p).squaredNorm() <= r * r) near->push_back(k);
  });
}

// fn(q, r) for every world-frame disc of agent i at the start of this sub-step
// (IndexNeighbours), and fn(qi, ri, qj, rj) for every pair of a disc of i and a disc of the
// agent in slot k.
template <typename Fn>
void Crowd::ForEachSubstepDisc(size_t i, Fn&& fn) const {
  const Impl::Slots& sl = impl_->slots;
  const int own = sl.of[i];
  for (int a = sl.disc_begin[own]; a < sl.disc_begin[own + 1]; ++a) fn(sl.disc_c_m[a], sl.disc_r_m[a]);
}

template <typename Fn>
void Crowd::ForEachDiscPair(size_t i, int k, Fn&& fn) const {
  const Impl::Slots& sl = impl_->slots;
  const int own = sl.of[i];
  for (int a = sl.disc_begin[own]; a < sl.disc_begin[own + 1]; ++a)
    for (int b = sl.disc_begin[k]; b < sl.disc_begin[k + 1]; ++b)
      fn(sl.disc_c_m[a], sl.disc_r_m[a], sl.disc_c_m[b], sl.disc_r_m[b]);
}

// The grid of this step's positions, and how far each agent's potential reaches: |r| beyond
// which b > b_cut for its step y = v Δt (HM95 eq. 4), plus its footprint.
void Crowd::IndexNeighbours() {
  Impl& m = *impl_;
  const SocialForceParams& sf = m.config.social_force;
  const size_t n = states_.size();
  m.positions.resize(n);
  for (size_t i = 0; i < n; ++i)
    m.positions[i] = states_[i].active ? states_[i].p_W : Eigen::Vector2d(NAN, NAN);
  const bool csm = m.config.model == CrowdModel::kCollisionFreeSpeed;
  m.grid.Build(m.positions, csm ? 1.0 : std::max(1.0, 0.5 * m.search_radius_m));
  if (csm) {
    Impl::Slots& sl = m.slots;
    const std::vector<int>& order = m.grid.Order();
    sl.of.assign(n, -1);
    sl.p_m.resize(order.size());
    sl.v_mps.resize(order.size());
    sl.bound_r_m.resize(order.size());
    sl.disc_c_m.clear();
    sl.disc_r_m.clear();
    sl.disc_begin.assign(1, 0);
    for (size_t k = 0; k < order.size(); ++k) {
      const int j = order[k];
      sl.of[j] = static_cast<int>(k);
      sl.p_m[k] = states_[j].p_W;
      sl.v_mps[k] = states_[j].v_W;
      sl.bound_r_m[k] = m.agents[j].bound_r;
      ForEachDisc(m.agents[j].discs, states_[j].p_W, states_[j].heading_rad, [&](const Eigen::Vector2d& q, double r) {
        sl.disc_c_m.push_back(q);
        sl.disc_r_m.push_back(r);
      });
      sl.disc_begin.push_back(static_cast<int>(sl.disc_c_m.size()));
    }
    return;
  }
  const double b_cut = -sf.agent_range_m * std::log(sf.potential_cutoff);
  m.reach_m.resize(n);
  for (size_t j = 0; j < n; ++j) {
    const double y = states_[j].v_W.norm() * sf.step_time_s;
    m.reach_m[j] = 0.5 * (y + std::sqrt(4.0 * b_cut * b_cut + y * y)) + m.agents[j].bound_r;
  }
}

// The sum of the forces on agent i (per unit mass), in the order of docs/crowds.md's table.
Eigen::Vector2d Crowd::Acceleration_mps2(size_t i, double cos_view, double half_vision,
                                         bool fresh_fluctuation) {
  Impl::Agent& a = impl_->agents[i];
  const AgentState& st = states_[i];
  const SocialForceParams& sf = impl_->config.social_force;
  // Standing and stopped agents hold their anchor (they step back to it when pushed).
  const bool holding = Holding(i);
  Eigen::Vector2d e(std::cos(st.heading_rad), std::sin(st.heading_rad));
  Eigen::Vector2d f = DrivingForce_mps2(i, holding, &e);
  AddAgentRepulsion(i, e, holding, cos_view, &f);
  AddObstacleRepulsion(i, &f);
  if (st.group_id >= 0 && !holding) AddGroupForces(i, e, half_vision, &f);
  // Fluctuation ξ (HM95 eq. 8), a fresh draw every kFluctuationPeriod_s.
  if (fresh_fluctuation)
    a.xi = Eigen::Vector2d(a.rng.Normal(), a.rng.Normal()) * sf.fluctuation_mps2;
  if (!holding) f += a.xi;
  return f;
}

bool Crowd::Holding(size_t i) const {
  const Impl::Agent& a = impl_->agents[i];
  return a.standing || a.stop_until > time_s_ - 1e-9 || (time_s_ <= 0.0 && a.flow < 0);
}

Eigen::Vector2d Crowd::DesiredVelocity_mps(size_t i, bool holding) const {
  const Impl::Agent& a = impl_->agents[i];
  const AgentState& st = states_[i];
  if (holding) {
    const Eigen::Vector2d back = a.anchor - st.p_W;
    const double d = back.norm();
    return d > 0.05 ? Eigen::Vector2d(back / d * std::min(0.5, d)) : Eigen::Vector2d(0, 0);
  }
  const Eigen::Vector2d to = a.route[a.waypoint] - st.p_W;
  const double d = to.norm();
  double speed = a.v0;
  const bool last = a.waypoint + 1 == a.route.size();
  if (last && a.end == PathEnd::kStop) speed *= std::min(1.0, d / kArrivalSlowdown_m);
  return SafeNormal(to, d) * speed;
}

// Driving term (HM95 eq. 2). `e_W`: the walking direction (set when walking).
Eigen::Vector2d Crowd::DrivingForce_mps2(size_t i, bool holding, Eigen::Vector2d* e_W) const {
  const AgentState& st = states_[i];
  const Eigen::Vector2d v_desired = DesiredVelocity_mps(i, holding);
  if (!holding) {
    const Eigen::Vector2d to = impl_->agents[i].route[impl_->agents[i].waypoint] - st.p_W;
    *e_W = SafeNormal(to, to.norm());
  }
  return (v_desired - st.v_W) / impl_->config.social_force.relaxation_time_s;
}

// Repulsion from other agents (HM95 eqs. 3–4, 7): the elliptical potential of β about its step
// y = v_β Δt, seen from the nearest pair of footprint discs; and the passing side. The crowd's
// hot loop: flatten inlines the grid walk and the disc loops into one loop (12 % faster at 1000
// agents than the call GCC leaves otherwise).
[[gnu::flatten]] void Crowd::AddAgentRepulsion(size_t i, const Eigen::Vector2d& e_W, bool holding,
                                               double cos_view, Eigen::Vector2d* f_mps2) const {
  const Impl& m = *impl_;
  const SocialForceParams& sf = m.config.social_force;
  const Impl::Agent& a = m.agents[i];
  const AgentState& st = states_[i];
  // Locals, not the caller's vectors: the pair loop keeps them in registers; the agent's own
  // heading is turned into a vector once, not per neighbour.
  const Eigen::Vector2d e = e_W;
  Eigen::Vector2d f = *f_mps2;
  const Eigen::Vector2d forward = Unit(st.heading_rad);
  m.grid.ForEachCandidate(st.p_W, m.search_radius_m, [&](int j) {
    if (j == static_cast<int>(i) || !states_[j].active) return;
    const AgentState& sj = states_[j];
    // β's potential reaches as far as its own step allows (see search_radius_m).
    const double reach = m.reach_m[j] + a.bound_r;
    if ((sj.p_W - st.p_W).squaredNorm() > reach * reach) return;
    double best_gap = kInf;
    Eigen::Vector2d best_d(1, 0);
    ForEachDisc(a.discs, st.p_W, forward, [&](const Eigen::Vector2d& qi, double ri) {
      ForEachDisc(m.agents[j].discs, sj.p_W, sj.heading_rad,
                  [&](const Eigen::Vector2d& qj, double rj) {
                    const Eigen::Vector2d d = qi - qj;
                    const double gap = d.norm() - ri - rj;
                    if (gap < best_gap) best_gap = gap, best_d = d;
                  });
    });
    const Eigen::Vector2d n_ij = SafeNormal(best_d, best_d.norm());
    const Eigen::Vector2d r = n_ij * std::max(best_gap + 2.0 * sf.reference_radius_m, 0.05);
    const Eigen::Vector2d y = sj.v_W * sf.step_time_s;
    const double r_norm = r.norm(), ry_norm = (r - y).norm();
    const double s = r_norm + ry_norm;
    const double b = 0.5 * std::sqrt(std::max(s * s - y.squaredNorm(), 1e-8));
    const double potential = sf.agent_strength_m2ps2 * std::exp(-b / sf.agent_range_m);
    Eigen::Vector2d force = potential / sf.agent_range_m * s / (4.0 * b) *
                            (r / r_norm + (ry_norm > 1e-9 ? Eigen::Vector2d((r - y) / ry_norm)
                                                          : Eigen::Vector2d(r / r_norm)));
    // Anisotropy (HM95 eq. 7): weaker from what lies behind (outside the view angle 2φ).
    const bool in_view = e.dot(-force) >= force.norm() * cos_view;
    force *= in_view ? 1.0 : sf.out_of_view_weight;
    f += force;
    // Passing side: someone ahead and approaching → a push to the right of the walking
    // direction, scaled like the potential.
    const Eigen::Vector2d to_j = -n_ij;
    if (!holding && to_j.dot(e) > 0.7 && (sj.v_W - st.v_W).dot(to_j) < 0.0)
      f += Right(e) * sf.keep_right_mps2 * potential / sf.agent_strength_m2ps2;
  });
  *f_mps2 = f;
}

template <typename F>
void Crowd::ForEachObstacleNear(const Eigen::Vector2d& q, double r, F&& f) const {
  const Impl& m = *impl_;
  const CrowdConfig& c = m.config;
  f(Eigen::Vector2d(1, 0), q.x() - r - c.walkable_min_m.x());
  f(Eigen::Vector2d(-1, 0), c.walkable_max_m.x() - q.x() - r);
  f(Eigen::Vector2d(0, 1), q.y() - r - c.walkable_min_m.y());
  f(Eigen::Vector2d(0, -1), c.walkable_max_m.y() - q.y() - r);
  for (const auto& o : m.obstacles_now) {
    const Eigen::Vector2d d = q - o.center_m;
    const double dn = d.norm();
    f(SafeNormal(d, dn), dn - o.radius_m - r);
  }
  for (int k : m.wall_grid.Near(q)) {
    const Wall& w = c.walls[k];
    const Eigen::Vector2d d = q - ClosestPointOnSegment(w.a_m, w.b_m, q);
    const double dn = d.norm();
    f(SafeNormal(d, dn), dn - w.half_thickness_m - r);
  }
}

// Walls and pillars (HM95 eq. 5): U⁰ exp(−d/R) from the nearest point, d from each disc's rim.
void Crowd::AddObstacleRepulsion(size_t i, Eigen::Vector2d* f_mps2) const {
  const SocialForceParams& sf = impl_->config.social_force;
  const AgentState& st = states_[i];
  Eigen::Vector2d f = *f_mps2;
  const double k = sf.obstacle_strength_m2ps2 / sf.obstacle_range_m;
  ForEachDisc(impl_->agents[i].discs, st.p_W, st.heading_rad, [&](const Eigen::Vector2d& q, double r) {
    ForEachObstacleNear(q, r, [&](const Eigen::Vector2d& normal, double d) {
      if (d < 1.5) f += normal * k * std::exp(-std::max(d, 0.0) / sf.obstacle_range_m);
    });
  });
  *f_mps2 = f;
}

// Group terms (Moussaïd et al. 2010, eqs. 2–4): gaze, attraction to the centre of mass,
// repulsion between members.
void Crowd::AddGroupForces(size_t i, const Eigen::Vector2d& e, double half_vision,
                           Eigen::Vector2d* f_mps2) {
  const GroupTerms g = GroupTermsOf(i, e, half_vision);
  *f_mps2 += -impl_->config.social_force.group_gaze * g.gaze_turn_rad * states_[i].v_W + g.pull_mps2;
}

Crowd::GroupTerms Crowd::GroupTermsOf(size_t i, const Eigen::Vector2d& e, double half_vision) {
  Impl& m = *impl_;
  const SocialForceParams& sf = m.config.social_force;
  const AgentState& st = states_[i];
  GroupTerms out;
  const std::vector<int>& members = m.groups[st.group_id];
  if (members.size() < 2) return out;
  Eigen::Vector2d& f = out.pull_mps2;
  Eigen::Vector2d com(0, 0);
  for (int k : members) com += states_[k].p_W;
  com /= static_cast<double>(members.size());
  const Eigen::Vector2d to_com = com - st.p_W;
  const double d_com = to_com.norm();
  // Gaze: the head turns by α to keep the centre of mass within the vision field φ; walking
  // slows in proportion (f_vis = −β₁ α V).
  if (d_com > 1e-6) {
    const double angle = std::acos(std::clamp(e.dot(to_com / d_com), -1.0, 1.0));
    out.gaze_turn_rad = std::max(0.0, angle - half_vision);
  }
  // Attraction to the centre of mass beyond (N − 1)/2 m.
  if (d_com > 0.5 * (members.size() - 1)) f += sf.group_attraction * to_com / d_com;
  // Repulsion between members that come too close.
  for (int k : members) {
    if (k == static_cast<int>(i)) continue;
    const Eigen::Vector2d d = st.p_W - states_[k].p_W;
    const double gap =
        d.norm() - m.agents[i].discs.front().radius_m - m.agents[k].discs.front().radius_m;
    if (gap < sf.group_safety_gap_m) f += sf.group_repulsion * SafeNormal(d, d.norm());
  }
  return out;
}

// Semi-implicit Euler, speed capped at v_max = 1.3 v⁰ (HM95 eq. 6); a holding agent steps at
// most 0.6 m/s.
void Crowd::StepVelocityAndPosition(size_t i, double h) {
  Impl::Agent& a = impl_->agents[i];
  AgentState& st = states_[i];
  st.v_W += a.accel * h;
  const double cap = a.standing || a.stop_until > time_s_ || (time_s_ <= 0.0 && a.flow < 0)
                         ? 0.6
                         : impl_->config.social_force.max_speed_factor * a.v0;
  const double speed = st.v_W.norm();
  if (speed > cap) st.v_W *= cap / speed;
  a.step_start = st.p_W;  // for the velocity after the projection
  st.p_W += st.v_W * h;
}

// Heading follows the velocity once it is clear of jitter, at most turn_rate per second; turned
// before the contact projection so that turning footprints do not overlap.
void Crowd::TurnHeading(size_t i, double h) {
  const Impl::Agent& a = impl_->agents[i];
  AgentState& st = states_[i];
  const double speed_now = st.v_W.norm();
  double target = st.heading_rad;
  if (speed_now > 0.15) {
    target = std::atan2(st.v_W.y(), st.v_W.x());
  } else if (!a.standing && a.stop_until <= time_s_ && a.waypoint < a.route.size()) {
    const Eigen::Vector2d to = a.route[a.waypoint] - st.p_W;
    if (to.norm() > 0.3) target = std::atan2(to.y(), to.x());
  }
  const double turn = std::clamp(WrapAngle(target - st.heading_rad),
                                 -a.profile->turn_rate_radps * h, a.profile->turn_rate_radps * h);
  st.heading_rad = WrapAngle(st.heading_rad + turn);
}

// Hard contact: overlapping footprints are pushed apart along the line between their nearest
// discs (Gauss–Seidel, CrowdConfig::projection_iterations sweeps; scripted agents do not give
// way), then confined to the walkable area and out of pillars. Velocities become the step's
// displacement, headings turn towards them at the kind's turn rate.
void Crowd::Project(bool settle) {
  Impl& m = *impl_;
  const size_t n = states_.size();
  const bool first_order = m.config.model == CrowdModel::kCollisionFreeSpeed;
  // Compact copies of what the contact loops read (positions, headings, velocities, footprint
  // discs): a few cache lines per pair instead of two whole agents.
  Impl::Contacts& c = m.contacts;
  m.positions.resize(n);
  c.forward.resize(n);
  c.v_mps.resize(n);
  c.movable.resize(n);
  c.bound_r_m.resize(n);
  c.disc_begin.assign(1, 0);
  c.discs.clear();
  for (size_t i = 0; i < n; ++i) {
    m.positions[i] = states_[i].active ? states_[i].p_W : Eigen::Vector2d(NAN, NAN);
    c.forward[i] = Unit(states_[i].heading_rad);
    c.v_mps[i] = states_[i].v_W;
    c.movable[i] = m.agents[i].social && states_[i].active;
    c.bound_r_m[i] = m.agents[i].bound_r;
    c.discs.insert(c.discs.end(), m.agents[i].discs.begin(), m.agents[i].discs.end());
    c.disc_begin.push_back(static_cast<int>(c.discs.size()));
  }
  std::vector<Eigen::Vector2d>& p = m.positions;  // the positions being corrected
  m.grid.Build(p, kContactCell_m);
  std::vector<std::pair<int, int>> pairs;
  for (size_t i = 0; i < n; ++i) {
    if (!states_[i].active) continue;
    m.grid.ForEachCandidate(p[i], c.bound_r_m[i] + m.max_bound_r + 0.1, [&](int j) {
      if (j <= static_cast<int>(i)) return;  // an inactive j has a NaN position: never near
      if (!c.movable[i] && !c.movable[j]) return;
      if ((p[j] - p[i]).norm() < c.bound_r_m[i] + c.bound_r_m[j] + 0.1)
        pairs.emplace_back(static_cast<int>(i), j);
    });
  }
  // A sweep that moves nobody leaves the next sweep nothing to do: stop there.
  bool moved = true;
  for (int iter = 0; iter < m.config.projection_iterations && moved; ++iter) {
    moved = false;
    for (const auto& [i, j] : pairs) {
      double deepest = 0.0;
      Eigen::Vector2d normal(1, 0);
      for (int a = c.disc_begin[i]; a < c.disc_begin[i + 1]; ++a) {
        const Eigen::Vector2d qi = p[i] + c.discs[a].forward_m * c.forward[i];
        for (int b = c.disc_begin[j]; b < c.disc_begin[j + 1]; ++b) {
          const Eigen::Vector2d d = qi - (p[j] + c.discs[b].forward_m * c.forward[j]);
          const double dn = d.norm();
          const double pen = c.discs[a].radius_m + c.discs[b].radius_m - dn;
          if (pen > deepest) deepest = pen, normal = SafeNormal(d, dn);
        }
      }
      if (deepest <= 0.0) continue;
      double wi = c.movable[i] ? 1.0 : 0.0, wj = c.movable[j] ? 1.0 : 0.0;
      if (first_order && wi > 0 && wj > 0) {
        // Contacts only separate: the one closing in gives way (no one is shoved ahead).
        const double ci = std::max(0.0, -c.v_mps[i].dot(normal)), cj = std::max(0.0, c.v_mps[j].dot(normal));
        wi = ci + 0.05, wj = cj + 0.05;
      }
      const double push = (deepest + 1e-4) / (wi + wj);
      p[i] += normal * push * wi;
      p[j] -= normal * push * wj;
      moved = true;
    }
    for (size_t i = 0; i < n; ++i) {
      if (!c.movable[i]) continue;
      for (int a = c.disc_begin[i]; a < c.disc_begin[i + 1]; ++a) {
        const Eigen::Vector2d q = p[i] + c.discs[a].forward_m * c.forward[i];
        const double r = c.discs[a].radius_m;
        Eigen::Vector2d shift(0, 0);
        const Eigen::Vector2d lo = m.config.walkable_min_m.array() + r;
        const Eigen::Vector2d hi = m.config.walkable_max_m.array() - r;
        const Eigen::Vector2d clamped = q.cwiseMax(lo).cwiseMin(hi);
        shift += clamped - q;
        for (const auto& o : m.obstacles_now) {
          const Eigen::Vector2d d = q + shift - o.center_m;
          const double dn = d.norm();
          if (dn < o.radius_m + r) shift += SafeNormal(d, dn) * (o.radius_m + r - dn);
        }
        for (int k : m.wall_grid.Near(q)) {
          const Wall& w = m.config.walls[k];
          const Eigen::Vector2d at = q + shift;
          const Eigen::Vector2d d = at - ClosestPointOnSegment(w.a_m, w.b_m, at);
          const double dn = d.norm(), reach = w.half_thickness_m + r;
          if (dn < reach) shift += SafeNormal(d, dn) * (reach - dn);
        }
        if (shift.x() != 0.0 || shift.y() != 0.0) p[i] += shift, moved = true;
      }
    }
  }
  for (size_t i = 0; i < n; ++i)
    if (states_[i].active) states_[i].p_W = p[i];
  auto movable = [&](size_t i) { return c.movable[i] != 0; };
  if (settle) return;
  for (size_t i = 0; i < n; ++i) {
    if (!movable(i)) continue;
    Impl::Agent& a = m.agents[i];
    AgentState& st = states_[i];
    const Eigen::Vector2d step = st.p_W - a.step_start;
    st.v_W = step / last_h_;
    if (first_order) {  // a contact never makes anyone walk faster than they want
      const double cap = std::max(Holding(i) ? 0.6 : a.v0, a.v_next.norm());
      if (st.v_W.norm() > cap) st.v_W *= cap / st.v_W.norm();
    }
    st.speed_mps = st.v_W.norm();
    st.odometer_m += step.dot(c.forward[i]);
    st.gait_phase_rad =
        2.0 * M_PI * (st.odometer_m / GaitCycleLength(specs_[i]) -
                      std::floor(st.odometer_m / GaitCycleLength(specs_[i])));
  }
}

// Waypoints, ends of routes and sinks.
void Crowd::FollowRoutes() {
  Impl& m = *impl_;
  for (size_t i = 0; i < states_.size(); ++i) {
    Impl::Agent& a = m.agents[i];
    AgentState& st = states_[i];
    if (!a.social || !st.active || a.standing || a.route.empty()) continue;
    for (size_t d = 0; d < m.config.density.size() && d < 32; ++d)
      if (m.config.density[d].region.Contains(st.p_W)) a.entered |= 1u << d;
    if (a.stop_until > 0.0 && a.stop_until <= time_s_) a.stop_until = kNotStopped;  // resumes
    if (a.has_sink && a.waypoint + 1 == a.route.size() && a.sink.Contains(st.p_W)) {
      Deactivate(static_cast<int>(i));
      continue;
    }
    const Eigen::Vector2d to = a.route[a.waypoint] - st.p_W;
    const double d = to.norm();
    const bool last = a.waypoint + 1 == a.route.size();
    if (!last) {
      // Reached when near, or once past the line through it across the way in (walkers in a
      // stream pass a waypoint side by side rather than all through one point).
      const Eigen::Vector2d in = a.waypoint > 0 ? Eigen::Vector2d(a.route[a.waypoint] - a.route[a.waypoint - 1])
                                                : Eigen::Vector2d(-to);
      const bool reached = d < kWaypointReach_m || (-to).dot(in) > 0.0;
      // Among walls, only once the next one is in sight: nobody cuts a corner into a wall.
      if (reached && (!m.nav || m.nav->plan().Clear(st.p_W, a.route[a.waypoint + 1], kSightHalfWidth_m)))
        ++a.waypoint;
      continue;
    }
    // A goal point that a wall, a pillar or others keep it from counts as reached once it is
    // close and no longer getting closer.
    const bool blocked = d < kWaypointReach_m && st.v_W.dot(to) < 0.05 * d;
    if (d > kGoalReach_m && !(blocked && a.end != PathEnd::kStop)) continue;
    switch (a.end) {
      case PathEnd::kStop:
        break;
      case PathEnd::kLeave:
        Deactivate(static_cast<int>(i));
        break;
      case PathEnd::kLoop:
        a.waypoint = 0;
        break;
      case PathEnd::kBounce:
        std::reverse(a.route.begin(), a.route.end());
        a.waypoint = a.route.size() > 1 ? 1 : 0;
        break;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Queries

std::vector<std::pair<Eigen::Vector2d, double>> Crowd::FootprintDiscs(int index) const {
  std::vector<std::pair<Eigen::Vector2d, double>> out;
  ForEachDisc(impl_->agents[index].discs, states_[index].p_W, states_[index].heading_rad,
              [&](const Eigen::Vector2d& q, double r) { out.emplace_back(q, r); });
  return out;
}

std::optional<Eigen::Vector2d> Crowd::Goal(int index) const {
  const Impl::Agent& a = impl_->agents[index];
  if (!a.social || !states_[index].active || a.standing || a.stop_until > time_s_ ||
      a.waypoint >= a.route.size())
    return std::nullopt;
  const bool last = a.waypoint + 1 == a.route.size();
  if (last && a.end == PathEnd::kStop && (a.route.back() - states_[index].p_W).norm() < kGoalReach_m)
    return std::nullopt;
  return a.route[a.waypoint];
}

FootprintOverlap Crowd::Overlap() const {
  const Impl& m = *impl_;
  FootprintOverlap o;
  std::vector<Eigen::Vector2d> pts(states_.size());
  for (size_t i = 0; i < states_.size(); ++i)
    pts[i] = states_[i].active ? states_[i].p_W : Eigen::Vector2d(NAN, NAN);
  SpatialGrid grid;
  grid.Build(pts, std::max(0.5, 2.0 * m.max_bound_r));
  for (size_t i = 0; i < states_.size(); ++i) {
    if (!states_[i].active) continue;
    grid.ForEachCandidate(pts[i], m.agents[i].bound_r + m.max_bound_r, [&](int j) {
      if (j <= static_cast<int>(i) || !states_[j].active) return;
      double deepest = 0.0;
      ForEachDisc(m.agents[i].discs, pts[i], states_[i].heading_rad, [&](const Eigen::Vector2d& qi, double ri) {
        ForEachDisc(m.agents[j].discs, pts[j], states_[j].heading_rad,
                    [&](const Eigen::Vector2d& qj, double rj) {
                      deepest = std::max(deepest, ri + rj - (qi - qj).norm());
                    });
      });
      o.max_depth_m = std::max(o.max_depth_m, deepest);
      if (deepest > kOverlapReport_m) ++o.pairs;
    });
  }
  return o;
}

std::vector<DensityHoldStats> Crowd::DensityStats() const {
  const Impl& m = *impl_;
  std::vector<DensityHoldStats> out;
  for (size_t d = 0; d < m.control.size(); ++d) {
    DensityHoldStats s = m.control[d].stats;
    s.pool_bodies = 0;
    for (const std::string& name : m.config.density[d].flows)
      for (size_t i = 0; i < specs_.size(); ++i)
        if (m.agents[i].flow >= 0 && m.config.flows[m.agents[i].flow].name == name) ++s.pool_bodies;
    out.push_back(s);
  }
  return out;
}

double Crowd::Density(const Region& region) const {
  double persons = 0.0;
  for (const AgentState& s : states_)
    if (s.active && region.Contains(s.p_W)) persons += Profile(s.kind).persons;
  return persons / region.Area_m2();
}

}  // namespace crowdbench::crowds

#include "apps/scenario.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <string_view>
#include <utility>

#include "common/config_yaml.h"
#include "common/error.h"
#include "common/geometry.h"
#include "common/files.h"
#include "common/rng.h"
#include "crowds/agent.h"
#include "crowds/body.h"
#include "crowds/crowd.h"
#include "crowds/kinds.h"

// A scenario is the composition of the modules' configs: each module declares its keys, types,
// ranges and meanings once, in its config's Serialize (common/config.h); this file puts those
// sections together, adds the checks that span modules (a region inside the hall, a sensor view
// on the floor, ids unique across the lists, flows that exist), and derives what comes from the
// seed once the whole file has been read, so that the seed's place in the file does not matter.

namespace crowdbench::apps {
namespace {

using config::Archive;
using config::Closed;
using config::IntRange;
using config::Num;
using config::OpenClosed;

using config::Xy;


// ---------------------------------------------------------------------------------------------
// Limits on what a scenario may ask for, checked before any work starts.

/// Bodies in the scene (explicit agents, spawned ones and the flows' pools): each is a MuJoCo
/// body of ~20 geoms, and the crowd's contact projection grows with their number.
constexpr size_t kMaxBodies = 20000;
/// Frames × pixels of one run (600 frames of 4096 × 4096, or 30 000 of 640 × 480 ≈ 2 h of
/// rendering on a 2-core CPU).
constexpr double kMaxPixelFrames = 1e10;
/// Memory a frame's images take per pixel: measured 7 GB for two frames at 4096 × 4096 with
/// every channel and the previous frame kept, i.e. ≈ 420 B per pixel; 450 is taken.
constexpr double kBytesPerPixel = 450;
/// Memory a run may plan to take (bytes): a third of the 24 GiB machine the bench is built for.
constexpr double kMaxMemory_bytes = 8.0 * (1u << 30);

// ---------------------------------------------------------------------------------------------
// Regions on the floor, as a scenario gives them.

struct Context {
  const scenes::HallConfig* hall = nullptr;
  const sim::CameraMount* camera = nullptr;
  const robot::RobotConfig* robot = nullptr;
  const std::vector<crowds::FlowSpec>* flows = nullptr;  ///< Flows read so far.
  const config::YamlDocument* doc = nullptr;             ///< Null unless reading a file.
};

bool InsideHall(const Eigen::Vector2d& p, const scenes::HallConfig& hall) {
  return InsideBoxClosed(p, hall.min_m, hall.max_m);
}

/// Clips a polygon to the hall's rectangle (Sutherland–Hodgman, one side at a time).
std::vector<Eigen::Vector2d> ClipToHall(std::vector<Eigen::Vector2d> poly,
                                        const scenes::HallConfig& hall) {
  for (int axis = 0; axis < 2; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const double bound = side == 0 ? hall.min_m[axis] : hall.max_m[axis];
      auto inside = [&](const Eigen::Vector2d& p) {
        return side == 0 ? p[axis] >= bound : p[axis] <= bound;
      };
      std::vector<Eigen::Vector2d> out;
      for (size_t i = 0; i < poly.size(); ++i) {
        const Eigen::Vector2d &a = poly[i], &b = poly[(i + 1) % poly.size()];
        if (inside(a)) out.push_back(a);
        if (inside(a) != inside(b)) {
          const double t = (bound - a[axis]) / (b[axis] - a[axis]);
          out.push_back(a + t * (b - a));
        }
      }
      poly = std::move(out);
    }
  }
  return poly;
}

/// The sensor's horizontal field of view on the floor out to `range_m`, from the robot's start,
/// clipped to the hall.
std::vector<Eigen::Vector2d> SensorView(const sim::CameraMount& cam, const robot::RobotConfig& robot,
                                        double range_m, const scenes::HallConfig& hall) {
  const double half = std::atan(std::tan(0.5 * cam.fovy_deg * M_PI / 180.0) * cam.width_px /
                                cam.height_px);
  const robot::Pose2 start = robot.Start();
  const Eigen::Vector2d eye = (start.X_WB() * cam.X_BC()).translation().head<2>();
  const double yaw = start.theta_rad + cam.yaw_deg * M_PI / 180.0;
  std::vector<Eigen::Vector2d> fan{eye};
  for (int k = 0; k <= 8; ++k) {
    const double a = yaw - half + 2.0 * half * k / 8.0;
    fan.push_back(eye + range_m * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return ClipToHall(std::move(fan), hall);
}

/// A region: {min_m, max_m} (a box; a corner left out is the hall's), {polygon_m} or, where
/// allowed, {sensor_range_m}.
struct RegionEntry {
  bool allow_sensor = false;
  const Context* context = nullptr;
  std::optional<Eigen::Vector2d> min_m, max_m;
  std::vector<Eigen::Vector2d> polygon_m;
  std::optional<double> sensor_range_m;
  crowds::Region region;  ///< The polygon, once read.

  void Serialize(Archive& a) {
    config::VisitOptional(a, {"min_m", "box corner with the smallest x and y", "the hall's"}, &min_m);
    config::VisitOptional(a, {"max_m", "opposite box corner", "the hall's"}, &max_m);
    a.VisitPoints({"polygon_m", "a polygon (at least 3 points)"}, &polygon_m, config::kCoordinate);
    if (allow_sensor) {
      config::VisitOptional(a, {"sensor_range_m", "the sensor's field of view on the floor to this range"},
                            &sensor_range_m, OpenClosed(0, 50));
    }
    if (a.Reading()) Resolve(a);
  }

  void Resolve(Archive& a) {
    const scenes::HallConfig& hall = *context->hall;
    const std::string hall_text = Xy(hall.min_m) + " to " + Xy(hall.max_m);
    const int forms = (min_m || max_m) + a.Given("polygon_m") + sensor_range_m.has_value();
    if (forms != 1) {
      a.FailHere(std::string("give exactly one of {min_m, max_m}, {polygon_m}") +
                 (allow_sensor ? " or {sensor_range_m}" : ""));
    }
    if (a.Given("polygon_m")) {
      if (polygon_m.size() < 3) a.Fail("polygon_m", "a polygon needs at least 3 points");
      for (size_t i = 0; i < polygon_m.size(); ++i) {
        a.Check(InsideHall(polygon_m[i], hall), "polygon_m[" + std::to_string(i) + "]",
                Xy(polygon_m[i]) + " lies outside the hall " + hall_text);
      }
      region.polygon_m = polygon_m;
      a.Check(region.Area_m2() >= 1e-3, "polygon_m", "the polygon has no area");
    } else if (sensor_range_m) {
      region.polygon_m = SensorView(*context->camera, *context->robot, *sensor_range_m, hall);
    } else {
      const Eigen::Vector2d lo = min_m.value_or(hall.min_m), hi = max_m.value_or(hall.max_m);
      a.Check(((hi - lo).array() > 0.0).all(), "max_m",
              "max_m must exceed min_m in x and y (min_m " + Xy(lo) + ", max_m " + Xy(hi) + ")");
      if (!InsideHall(lo, hall) || !InsideHall(hi, hall)) {
        a.FailHere("the box " + Xy(lo) + " to " + Xy(hi) + " leaves the hall " + hall_text);
      }
      region = crowds::Region::Box("", lo, hi);
    }
  }
};

/// Every point of a route inside the hall.
void CheckRoute(Archive& a, std::string_view key, const std::vector<Eigen::Vector2d>& route,
                const scenes::HallConfig& hall) {
  for (size_t i = 0; i < route.size(); ++i) {
    a.Check(InsideHall(route[i], hall), std::string(key) + "[" + std::to_string(i) + "]",
            Xy(route[i]) + " lies outside the hall " + Xy(hall.min_m) + " to " + Xy(hall.max_m));
  }
}

RegionEntry SensorRegion() {
  RegionEntry r;
  r.allow_sensor = true;
  return r;
}

struct FlowEntry {
  const Context* context = nullptr;
  crowds::FlowSpec spec;
  RegionEntry source, sink;
  bool capacity_given = false;

  void Serialize(Archive& a) {
    source.context = sink.context = context;
    a.Require("source", "source and sink are required (regions)");
    a.Require("sink", "source and sink are required (regions)");
    config::VisitStruct(a, {"source", "where its parties appear (a region, below)", "required"}, &source);
    config::VisitStruct(a, {"sink", "where they leave (a region)", "required"}, &sink);
    spec.Serialize(a);
    if (!a.Reading()) return;
    for (const crowds::FlowSpec& other : *context->flows) {
      a.Check(other.name != spec.name, "name", "flow \"" + spec.name + "\" is given twice");
    }
    CheckRoute(a, "via_m", spec.via_m, *context->hall);
    spec.source = source.region;
    spec.source.name = spec.name + ".source";
    spec.sink = sink.region;
    spec.sink.name = spec.name + ".sink";
    capacity_given = a.Given("capacity");
  }
};

struct DensityEntry {
  const Context* context = nullptr;
  size_t index = 0;
  std::string name;
  RegionEntry region = SensorRegion();
  crowds::DensityControl control;

  void Serialize(Archive& a) {
    region.context = context;
    a.Visit({"name", "the region's name in the report", "density<index>"}, &name);
    a.Require("region", "region is required");
    config::VisitStruct(a, {"region", "where the density is held (a region; sensor_range_m allowed)", "required"}, &region);
    control.Serialize(a);
    if (!a.Reading()) return;
    control.region = region.region;
    control.region.name = name;
    a.Check(control.region.polygon_m.size() >= 3 && control.region.Area_m2() >= 0.1, "region",
            "the region has (almost) no floor inside the hall");
    std::vector<std::string> names;
    for (const crowds::FlowSpec& f : *context->flows) names.push_back(f.name);
    for (size_t i = 0; i < control.flows.size(); ++i) {
      a.Check(std::count(names.begin(), names.end(), control.flows[i]) > 0,
              "flows[" + std::to_string(i) + "]",
              "no flow is called \"" + control.flows[i] + "\" (flows: " +
                  (names.empty() ? "none" : config::Join(names)) + ")");
    }
  }
};

// ---------------------------------------------------------------------------------------------
// The perception methods: the list to run, and each registered method's own section.

void SerializePerception(Archive& a, Scenario* sc) {
  const perception::MethodRegistry& registry = BuiltInMethods();
  const std::vector<std::string> names = registry.Names();
  const std::string meaning = "methods to run, each at most once ([]: none): " + config::Join(names);
  a.VisitNames({"methods", meaning}, &sc->methods);
  for (size_t i = 0; i < sc->methods.size(); ++i) {
    const std::string& name = sc->methods[i];
    const std::string at = "methods[" + std::to_string(i) + "]";
    a.Check(registry.Find(name) != nullptr, at,
            "unknown method \"" + name + "\" (allowed: " + config::Join(names) + ")");
    a.Check(std::count(sc->methods.begin(), sc->methods.begin() + i, name) == 0, at,
            "method \"" + name + "\" is listed twice");
  }
  for (const perception::MethodInfo& m : registry.methods()) {
    perception::MethodConfig* config = &sc->method_configs.At(m.name);
    a.VisitSection({m.name, m.summary}, [config](Archive& s) { config->Serialize(s); });
  }
}

// ---------------------------------------------------------------------------------------------
// The document.

/// What the file gives beyond the typed configuration, for the steps after reading.
struct Read {
  Context context;
  size_t explicit_agents = 0;
  std::vector<bool> id_given;        ///< Per explicit agent.
  std::vector<bool> capacity_given;  ///< Per flow.
  bool spawner_given = false;
  std::optional<int> sensor_seed;
  std::optional<double> f_px;
};

void SerializeSensor(Archive& a, Scenario* sc, Read* r) {
  sim::CameraMount& cam = sc->world.camera;
  sc->sensor.Serialize(a);
  if (a.Reading()) {
    // The model's image is the default (kinect_v2: 512 × 424 px at 365.5 px; registered, the
    // colour camera's).
    const render::ImageFormat image = render::CameraImageFormat(sc->sensor);
    cam.width_px = image.width_px;
    cam.height_px = image.height_px;
    cam.fovy_deg = image.fovy_deg;
  }
  cam.Serialize(a);
  config::VisitOptional(a, {"f_px", "focal length (square pixels, centred); instead of fovy_deg"},
                        &r->f_px, config::Open(1, 20000));
  if (a.Reading() && r->f_px) {
    a.Check(!a.Given("fovy_deg"), "f_px", "give fovy_deg or f_px, not both");
    // Square pixels, principal point at the centre: MuJoCo 2.2.2's camera has only fovy.
    cam.fovy_deg = 2.0 * std::atan(0.5 * cam.height_px / *r->f_px) * 180.0 / M_PI;
    a.Check(cam.fovy_deg >= 10 && cam.fovy_deg <= 120, "f_px",
            "gives a vertical field of view of " + Num(cam.fovy_deg) + " deg, outside [10, 120]");
  }
  config::VisitOptional(a, {"seed", "the noise's own seed, whatever the scenario seed", "the scenario's"},
                        &r->sensor_seed, IntRange{0, 2147483647});
  // The IR camera renders into a corner of the colour camera's image (Renderer::SideView).
  if (const render::RegistrationConfig* reg = sc->sensor.Registration())
    a.Check(reg->ir_width_px <= cam.width_px && reg->ir_height_px <= cam.height_px, "width_px",
            "with registration the colour camera (" + std::to_string(cam.width_px) + " x " +
                std::to_string(cam.height_px) + " px) must be at least the IR camera's " +
                std::to_string(reg->ir_width_px) + " x " + std::to_string(reg->ir_height_px));
}

/// What must keep clear of the scene's pillars, inner walls (cut at their doors) and obstacles.
robot::Obstructions Obstructions(const scenes::HallConfig& hall) {
  robot::Obstructions o;
  for (const scenes::Pillar& p : hall.pillars) o.pillars.push_back({p.center_m, p.radius_m});
  auto add = [&](const std::vector<scenes::WallPiece>& pieces, bool obstacle) {
    for (const scenes::WallPiece& w : pieces)
      if ((w.b_m - w.a_m).norm() > 0) o.walls.push_back({w.a_m, w.b_m, 0.5 * w.thickness_m, obstacle});
  };
  add(scenes::InnerWallPieces(hall), false);
  for (const scenes::Obstacle& obstacle : hall.obstacles) {
    add(scenes::EdgePieces(obstacle), true);
    o.solids.push_back(obstacle.Outline());
  }
  return o;
}

/// The robot, its route clear of the walls and pillars, and the sensor on it inside the hall.
void SerializeRobot(Archive& a, Scenario* sc, Read* r) {
  robot::RobotConfig& robot = sc->world.robot;
  robot.Serialize(a);
  if (!a.Checking()) return;
  const scenes::HallConfig& hall = sc->world.hall;
  if (const auto problem = robot::RouteProblem(robot, hall.min_m, hall.max_m, Obstructions(hall))) {
    const auto& [index, message] = *problem;
    if (index < 0) a.Fail("position_m", message + (a.Given("position_m") ? "" : " (the default)"));
    a.Fail("route_m", "route_m[" + std::to_string(index) + "] " + message);
  }
  const auto problem = sim::MountOutsideHall(sc->world.camera, robot.Start(), hall);
  if (!problem) return;
  const auto& [key, message] = *problem;
  if (key.rfind("robot.", 0) == 0) {
    const std::string own = key.substr(6);
    a.Fail(own, message + (a.Given(own) ? "" : " (the default)"));
  }
  if (r->context.doc && r->context.doc->Gives(key)) r->context.doc->FailAt(key, message);
  a.FailHere("the sensor (" + key + ") " + message);
}

/// Explicit ids are unique (an id left out is the list position + 1).
void CheckAgentIds(Archive& a, const Scenario& sc, const Read& r) {
  std::map<int, size_t> index_of_id;
  for (size_t i = 0; i < r.explicit_agents; ++i) {
    const int id = sc.world.agents[i].id;
    const auto [it, fresh] = index_of_id.emplace(id, i);
    if (fresh) continue;
    const std::string first = "agents[" + std::to_string(it->second) + "]";
    const std::string where = r.context.doc->Where(first);
    const std::string line = where.substr(where.find(':') + 1, where.rfind(':') - where.find(':') - 1);
    a.Fail("agents[" + std::to_string(i) + "].id",
           std::to_string(id) + (r.id_given[i] ? "" : " (list index + 1, as id is not given)") +
               " is already the id of " + first + " (line " + line + "); ids must be unique");
  }
}

void SerializeAgents(Archive& a, Scenario* sc, Read* r) {
  config::VisitStructs<crowds::AgentSpec>(a, {"agents", "people placed by hand"}, &sc->world.agents,
                                          [](size_t i) {
                                            crowds::AgentSpec s;
                                            s.id = static_cast<int>(i + 1);
                                            return s;
                                          });
  if (!a.Reading()) return;
  r->explicit_agents = sc->world.agents.size();
  for (size_t i = 0; i < r->explicit_agents; ++i) {
    r->id_given.push_back(r->context.doc->Gives("agents[" + std::to_string(i) + "].id"));
  }
  CheckAgentIds(a, *sc, *r);
}

/// Flows go into the crowd as each is read, so that a later flow sees the earlier names.
class FlowList final : public config::ListAccess {
 public:
  FlowList(Scenario* sc, Read* r) : sc_(sc), r_(r) {}
  size_t size() const override { return entries_.size(); }
  void Resize(size_t n) override {
    FlowEntry blank;
    blank.context = &r_->context;
    entries_.assign(n, blank);
    sc_->world.crowd.flows.clear();
    r_->capacity_given.clear();
  }
  void Element(Archive& a, size_t i) override {
    entries_[i].Serialize(a);
    if (!a.Reading()) return;
    sc_->world.crowd.flows.push_back(entries_[i].spec);
    r_->capacity_given.push_back(entries_[i].capacity_given);
  }

 private:
  Scenario* sc_;
  Read* r_;
  std::vector<FlowEntry> entries_;
};

/// groups, events, flows and density: the crowd's lists, at the top level of the file.
void SerializeCrowdLists(Archive& a, Scenario* sc, Read* r) {
  crowds::CrowdConfig& crowd = sc->world.crowd;
  config::VisitStructs(a, {"groups", "groups of social-force agents"}, &crowd.groups);
  config::VisitStructs(a, {"events", "scripted splits, merges, stops and joins"}, &crowd.events);
  for (size_t k = 0; a.Reading() && k < crowd.events.size(); ++k) {
    CheckRoute(a, "events[" + std::to_string(k) + "].route_m", crowd.events[k].route_m, sc->world.hall);
  }
  r->context.hall = &sc->world.hall;
  r->context.camera = &sc->world.camera;
  r->context.robot = &sc->world.robot;
  r->context.flows = &crowd.flows;
  FlowList flows(sc, r);
  a.VisitList({"flows", "sources of arriving parties"}, flows);
  const Context* ctx = &r->context;
  std::vector<DensityEntry> density;
  config::VisitStructs<DensityEntry>(a, {"density", "regions held at a target density"}, &density,
                                     [ctx](size_t i) {
                                       DensityEntry d;
                                       d.context = ctx;
                                       d.index = i;
                                       d.name = "density" + std::to_string(i);
                                       return d;
                                     });
  if (!a.Reading()) return;
  crowd.density.clear();
  for (const DensityEntry& d : density) crowd.density.push_back(d.control);
}

void SerializeName(Archive& a, std::string* name) {
  a.Visit({"name", "names the default output folder runs/<name>"}, name);
  if (!a.Checking()) return;
  a.Check(!name->empty(), "name", "must not be empty");
  bool printable = true;
  for (unsigned char c : *name) printable = printable && c >= 0x20 && c != 0x7f;
  a.Check(printable, "name", "holds a control character");
  a.Check(name->find_first_of("/\\") == std::string::npos && *name != "." && *name != "..", "name",
          "\"" + *name + "\" cannot name a folder (no '/', '\\', '.' or '..')");
}

void SerializeScenario(Archive& a, Scenario* sc, Read* r) {
  SerializeName(a, &sc->name);
  a.Visit({"seed", "every random draw derives from it"}, &sc->seed);
  a.Visit({"duration_s", "simulated time"}, &sc->duration_s, OpenClosed(0, 3600));
  a.Visit({"frame_rate_hz", "sensor frames per second"}, &sc->frame_rate_hz, OpenClosed(0, 120));
  config::VisitStruct(a, {"scene", "the hall: its walls, pillars, inner walls and obstacles"},
                      &sc->world.hall);
  a.VisitSection({"sensor", "the RGB-D sensor: model, mount on the robot, image, noise"},
                 [sc, r](Archive& s) { SerializeSensor(s, sc, r); });
  a.VisitSection({"robot", "the robot that carries the sensor: footprint, motion, odometry"},
                 [sc, r](Archive& s) { SerializeRobot(s, sc, r); });
  SerializeAgents(a, sc, r);
  config::VisitStruct(a, {"spawner", "agents placed at random"}, &sc->spawner);
  r->spawner_given = a.Reading() && a.Given("spawner");
  SerializeCrowdLists(a, sc, r);
  config::VisitStruct(a, {"crowd", "the motion model"}, &sc->world.crowd);
  config::VisitStruct(a, {"render", "tessellation and sampling"}, &sc->world.quality);
  a.VisitSection({"perception", "the methods and their parameters"},
                 [sc](Archive& p) { SerializePerception(p, sc); });
  a.VisitSection({"scoring", "which people count, and matching"}, [sc](Archive& s) {
    sc->scoring.Serialize(s);
    config::VisitStruct(s, {"groups", "seed 000's group measures: their population"},
                        &sc->group_scoring);
    config::VisitStruct(s, {"heads", "seed 002's head match: its radius and what it is measured from"},
                        &sc->head_scoring);
  });
  a.VisitSection({"outputs", "what a run writes"}, [sc](Archive& o) {
    o.Visit({"save_frames", "per-frame pictures (as --save-frames)"}, &sc->save_frames);
  });
  a.VisitSection({"ground_truth", "what the ground truth computes"}, [sc](Archive& g) {
    g.Visit({"visibility", "per-person visibility (id passes per frame)"}, &sc->visibility);
  });
  config::VisitStruct(a, {"randomise", "domain randomisation per seed: sensor pose, lights, surfaces"},
                      &sc->randomise);
}

// ---------------------------------------------------------------------------------------------
// After reading: what comes from the seed, and the crowd assembled once.

/// The agent the robot guides or follows is one of the file's; no scripted agent's path runs
/// through a robot that stands still (scripted agents give way to nobody).
void CheckRobotAgents(const Scenario& sc, const Read& r, const config::YamlDocument& doc) {
  const robot::RobotConfig& robot = sc.world.robot;
  if (robot.agent) {
    bool found = false;
    for (size_t i = 0; i < r.explicit_agents; ++i) found = found || sc.world.agents[i].id == *robot.agent;
    if (!found) {
      doc.FailAt("robot.agent", "no agent of the file has the id " + std::to_string(*robot.agent));
    }
  }
  // A scripted agent follows its path exactly, through any wall in its way. (Pillars are left
  // to the scenario: the footprint's bound radius overstates a walker's reach past a pillar by a
  // few centimetres, and the scenes pass close to them on purpose.)
  robot::Obstructions scene = Obstructions(sc.world.hall);
  scene.pillars.clear();
  for (size_t i = 0; i < r.explicit_agents; ++i) {
    const crowds::AgentSpec& a = sc.world.agents[i];
    if (a.motion != crowds::Motion::kScripted) continue;
    const double reach = crowds::FootprintBoundRadius(a.kind, a.height_m);
    for (size_t k = 0; k + 1 < a.path_m.size(); ++k)
      if (const auto problem = robot::LegProblem(scene, a.path_m[k], a.path_m[k + 1], reach))
        doc.FailAt("agents[" + std::to_string(i) + "].path_m",
                   *problem + " (a scripted agent follows its path exactly, its footprint " +
                       Num(std::round(reach * 100.0) / 100.0) +
                       " m round; route it clear or make it social_force)");
  }
  if (robot.motion != robot::Motion::kStatic) return;
  const robot::Robot parked(robot);
  for (size_t i = 0; i < r.explicit_agents; ++i) {
    const crowds::AgentSpec& a = sc.world.agents[i];
    if (a.motion != crowds::Motion::kScripted) continue;
    const double reach = crowds::FootprintBoundRadius(a.kind, a.height_m);
    for (size_t k = 0; k < a.path_m.size(); ++k) {
      const Eigen::Vector2d from = a.path_m[k], to = a.path_m[std::min(k + 1, a.path_m.size() - 1)];
      for (const robot::Disc& d : parked.Discs()) {
        const double gap = SegmentPointDistance(from, to, d.center_m) - d.radius_m - reach;
        if (gap >= 0.0) continue;
        doc.FailAt("agents[" + std::to_string(i) + "].path_m",
                   "the leg " + Xy(from) + " to " + Xy(to) + " runs through the robot at " +
                       Xy(robot.position_m) + " (a scripted agent gives way to nobody; route it " +
                       Num(std::ceil(-gap * 100.0) / 100.0) + " m wider, or make it social_force)");
      }
    }
  }
}

double Draw(Rng& rng, const std::array<double, 2>& range) { return rng.Uniform(range[0], range[1]); }

/// `value` with a small random tint, each channel in [0, 1].
Eigen::Vector3f Tinted(Rng& rng, double value) {
  Eigen::Vector3f c;
  for (int i = 0; i < 3; ++i) c[i] = static_cast<float>(std::clamp(value * rng.Uniform(0.9, 1.1), 0.0, 1.0));
  return c;
}

/// The draws of `randomise` (only those its switches leave on).
void Randomise(Scenario* sc) {
  const Randomisation& r = sc->randomise;
  Rng rng(StreamSeed(sc->seed, "randomise"));
  if (r.sensor) {
    sc->world.camera.height_m = Draw(rng, r.sensor_height_m);
    sc->world.camera.pitch_deg = Draw(rng, r.sensor_pitch_deg);
  }
  scenes::SceneLook& look = sc->world.hall.look;
  if (r.lighting) {
    const float scale = static_cast<float>(Draw(rng, r.light_scale));
    const Eigen::Vector3f tint = ColorTemperatureRgb(Draw(rng, r.color_temperature_k));
    const scenes::SceneLook plain;
    look.sun_rgb = (plain.sun_rgb.cwiseProduct(tint) * scale).cwiseMin(1.0f);
    look.ambient_rgb = (plain.ambient_rgb.cwiseProduct(tint) * scale).cwiseMin(1.0f);
    look.headlight_rgb = (plain.headlight_rgb.cwiseProduct(tint) * scale).cwiseMin(1.0f);
    const double tilt = Draw(rng, r.sun_tilt_deg) * M_PI / 180.0, azimuth = rng.Uniform(0.0, 2.0 * M_PI);
    look.sun_direction = {std::sin(tilt) * std::cos(azimuth), std::sin(tilt) * std::sin(azimuth), -std::cos(tilt)};
  }
  if (r.surfaces) {
    const double light = Draw(rng, r.floor_value);
    look.floor_rgb1 = Tinted(rng, light);
    look.floor_rgb2 = Tinted(rng, light * rng.Uniform(0.6, 0.9));
    look.floor_tile_m = std::exp(rng.Uniform(std::log(r.floor_tile_m[0]), std::log(r.floor_tile_m[1])));
    look.wall_rgb = Tinted(rng, Draw(rng, r.wall_value));
  }
}

/// A sitting person sits on an obstacle of seat height under the hips; its height is the seat's.
void SeatSittingAgents(Scenario* sc, const Read& r, const config::YamlDocument& doc) {
  for (size_t i = 0; i < r.explicit_agents; ++i) {
    crowds::AgentSpec& a = sc->world.agents[i];
    if (a.pose != crowds::Pose::kSitting) continue;
    const Eigen::Vector2d seat = crowds::SeatPoint_W(a);
    std::optional<double> height;
    for (const scenes::Obstacle& o : sc->world.hall.obstacles)
      if (o.height_m >= crowds::kMinSeatHeight_m && o.height_m <= crowds::kMaxSeatHeight_m &&
          PointInPolygon(o.Outline(), seat))
        height = o.height_m;
    if (!height) {
      doc.FailAt("agents[" + std::to_string(i) + "].pose",
                 "sitting needs something to sit on: no obstacle " + Num(crowds::kMinSeatHeight_m) +
                     " to " + Num(crowds::kMaxSeatHeight_m) + " m high under the seat at " + Xy(seat) +
                     ", " + Num(crowds::kSeatBehind_m) +
                     " m behind the agent (add a box to scene.obstacles: a bench or a chair)");
    }
    a.seat_height_m = *height;
  }
}

/// Clothing (drawn from the seed and the id, then what the file fixes) and the spawned agents.
void Finish(Scenario* sc, const Read& r, const config::YamlDocument& doc) {
  // sensor.seed, when given, fixes the noise whatever the scenario seed.
  if (r.sensor_seed) sc->sensor_seed = static_cast<uint64_t>(*r.sensor_seed);
  sc->sensor.seed = StreamSeed(sc->sensor_seed.value_or(sc->seed), "sensor");
  const robot::OdometryNoise& odometry = sc->world.robot.odometry;
  sc->world.odometry_seed = odometry.seed ? *odometry.seed : StreamSeed(sc->seed, "odometry");
  CheckRobotAgents(*sc, r, doc);
  SeatSittingAgents(sc, r, doc);
  if (sc->randomise.enabled) Randomise(sc);
  const uint64_t appearance_seed = StreamSeed(sc->seed, "appearance");
  for (size_t i = 0; i < r.explicit_agents; ++i) {
    crowds::AgentSpec& a = sc->world.agents[i];
    Rng rng(appearance_seed ^ Mix64(static_cast<uint64_t>(a.id)));
    a.appearance = crowds::RandomAppearance(rng);
    a.second_appearance = crowds::RandomAppearance(rng);  // push_wheelchair: the seated person
    a.appearance_given.ApplyTo(&a.appearance);
  }
  const crowds::SpawnerConfig& s = sc->spawner;
  if (s.count <= 0 || !r.spawner_given) return;
  const int64_t first = s.first_id, last = static_cast<int64_t>(s.first_id) + s.count - 1;
  for (size_t i = 0; i < r.explicit_agents; ++i) {
    const int id = sc->world.agents[i].id;
    if (id < first || id > last) continue;
    const std::string agent = "agents[" + std::to_string(i) + "]";
    const std::string where = doc.Where(agent);
    const std::string line = where.substr(where.find(':') + 1, where.rfind(':') - where.find(':') - 1);
    doc.FailAt("spawner.first_id", "spawned ids " + std::to_string(first) + " to " +
                                       std::to_string(last) + " include the id " + std::to_string(id) +
                                       " of " + agent + " (line " + line +
                                       "); choose a first_id past the explicit ids");
  }
  crowds::SpawnerConfig among_walls = s;
  crowds::CrowdConfig floor;
  sim::AddHallGeometry(sc->world.hall, &floor);
  among_walls.floor = crowds::FloorPlan::Of(floor);
  std::vector<crowds::AgentSpec> spawned =
      crowds::SpawnAgents(among_walls, StreamSeed(sc->seed, "spawner"));
  sc->world.agents.insert(sc->world.agents.end(), std::make_move_iterator(spawned.begin()),
                          std::make_move_iterator(spawned.end()));
}

/// Enough bodies for everyone on a flow's way. A fed flow keeps its share of the region full:
/// the region is crossed in about its diameter, the route in its length, so the route holds
/// length / diameter regions' worth of people (× 1.5 for slow parties). A Poisson flow holds
/// rate × transit time (walking at ≥ 0.7 m/s).
int FlowCapacity(const crowds::FlowSpec& fl, const crowds::CrowdConfig& c) {
  double length = 0;
  Eigen::Vector2d at = fl.source.Centroid();
  for (const auto& v : fl.via_m) length += (v - at).norm(), at = v;
  length += (fl.sink.Centroid() - at).norm();
  double need = 1.5 * fl.rate_pps * length / 0.7;
  for (const crowds::DensityControl& d : c.density) {
    if (!std::count(d.flows.begin(), d.flows.end(), fl.name)) continue;
    double peak = d.target_ppm2;
    for (const auto& [t, ppm2] : d.schedule) peak = std::max(peak, ppm2);
    const double area = d.region.Area_m2();
    need += 1.5 * peak * area / d.flows.size() * std::max(1.0, length / std::sqrt(area));
  }
  return std::clamp(static_cast<int>(std::ceil(need)) + 8, 8, 5000);
}

/// Where in the file a crowd problem about `key_path` (relative to the crowd's inputs) lies.
std::string FilePathOf(const std::string& key_path, const Scenario& sc, const Read& r) {
  if (key_path.rfind("agents[", 0) == 0) {
    const size_t i = std::stoul(key_path.substr(7));
    if (i < r.explicit_agents) return key_path;
    if (i < sc.world.agents.size() && sc.world.agents[i].pool_flow >= 0) {
      return "flows[" + std::to_string(sc.world.agents[i].pool_flow) + "]";
    }
    return "spawner";
  }
  for (std::string_view list : {"groups", "events", "flows", "density"}) {
    if (key_path.rfind(std::string(list) + "[", 0) == 0) return key_path;
  }
  return key_path.empty() ? "crowd" : "crowd." + key_path;
}

/// At most kMaxBodies bodies in the scene.
void CheckBodies(const Scenario& sc, const config::YamlDocument& doc) {
  if (sc.world.agents.size() > kMaxBodies) {
    doc.FailAt("", "the scene would hold " + std::to_string(sc.world.agents.size()) +
                       " bodies (agents, spawned and the flows' pools); at most " +
                       std::to_string(kMaxBodies));
  }
}

/// Bodies for the flows, ids for their arrivals, and the crowd's construction checks so that
/// inconsistent groups and events are reported at their place in the file.
void FinishCrowd(Scenario* sc, const Read& r, const config::YamlDocument& doc) {
  crowds::CrowdConfig& c = sc->world.crowd;
  int max_id = 0;
  for (const crowds::AgentSpec& a : sc->world.agents) max_id = std::max(max_id, a.id);
  c.first_arrival_id = std::max(1000, (max_id / 1000 + 1) * 1000);
  sc->world.crowd_seed = StreamSeed(sc->seed, "crowd");
  for (size_t f = 0; f < c.flows.size(); ++f) {
    crowds::FlowSpec& fl = c.flows[f];
    if (!r.capacity_given[f]) fl.capacity = FlowCapacity(fl, c);
    std::vector<crowds::AgentSpec> pool = crowds::FlowPoolSpecs(
        fl, static_cast<int>(crowds::kMaxAgentId + 1 + sc->world.agents.size()),
        StreamSeed(sc->seed, "flow.bodies." + fl.name));
    for (auto& s : pool) s.pool_flow = static_cast<int>(f);
    sc->world.agents.insert(sc->world.agents.end(), pool.begin(), pool.end());
    CheckBodies(*sc, doc);  // as each pool is added: hundreds of flows would exhaust memory
  }
  CheckBodies(*sc, doc);
  try {
    // The checks only: settling a crowded start costs more the more crowded it is, and the
    // run does that anyway.
    // With the hall's walls, as the world gives them (routes through the doors).
    crowds::CrowdConfig checked = c;
    sim::AddHallGeometry(sc->world.hall, &checked);
    crowds::Crowd::CheckInputs(sc->world.agents, std::move(checked), sc->world.crowd_seed);
  } catch (const ConfigError& e) {
    doc.FailAt(FilePathOf(e.key_path(), *sc, r), e.message());
  } catch (const Error& e) {
    doc.FailAt("", e.what());
  }
}

/// The cost a run of this scenario asks for, refused before any work starts.
void CheckCost(const Scenario& sc, const config::YamlDocument& doc) {
  const double pixels = static_cast<double>(sc.world.camera.width_px) * sc.world.camera.height_px;
  const double pixel_frames = pixels * sc.frame_count();
  if (pixel_frames > kMaxPixelFrames) {
    doc.FailAt("duration_s", Num(sc.frame_count()) + " frames of " +
                                 std::to_string(sc.world.camera.width_px) + " x " +
                                 std::to_string(sc.world.camera.height_px) + " px are " + Num(pixel_frames) +
                                 " pixels, more than a run may render (" + Num(kMaxPixelFrames) + ")");
  }
  const double memory_bytes = pixels * kBytesPerPixel;
  if (memory_bytes > kMaxMemory_bytes) {
    doc.FailAt("sensor.width_px", "a " + std::to_string(sc.world.camera.width_px) + " x " +
                                      std::to_string(sc.world.camera.height_px) + " px frame needs about " +
                                      Num(std::round(memory_bytes / (1u << 20))) + " MiB, more than a run may plan (" +
                                      Num(kMaxMemory_bytes / (1u << 30)) + " GiB)");
  }
}

}  // namespace

int Scenario::frame_count() const {
  return std::max(1, static_cast<int>(std::floor(duration_s * frame_rate_hz + 1e-9)));
}

void Randomisation::Serialize(Archive& a) {
  a.Visit({"enabled", "draw the sensor pose, lights and surfaces per seed"}, &enabled);
  a.Visit({"sensor", "draw the sensor's height and pitch"}, &sensor);
  a.Visit({"lighting", "draw the lights' intensity, direction and colour temperature"}, &lighting);
  a.Visit({"surfaces", "draw the floor's and walls' colours and the floor's checker size"}, &surfaces);
  const auto range = [&a](const config::Key& k, std::array<double, 2>* v, const config::Range& r) {
    a.VisitNumbers(k, *v, r, "[min, max]");
    a.Check((*v)[0] <= (*v)[1], std::string(k.name), "min must not exceed max");
  };
  range({"sensor_height_m", "range of the sensor's height"}, &sensor_height_m, config::Closed(0.1, 5));
  range({"sensor_pitch_deg", "range of the sensor's pitch"}, &sensor_pitch_deg, config::Closed(-60, 60));
  range({"light_scale", "range of the lights' intensity (1: the bench's hall)"}, &light_scale,
        config::Closed(0.05, 3));
  range({"sun_tilt_deg", "range of the directional light's angle from the vertical"}, &sun_tilt_deg,
        config::Closed(0, 80));
  range({"color_temperature_k", "range of the lights' colour temperature"}, &color_temperature_k,
        config::Closed(1000, 40000));
  range({"floor_value", "range of the floor's brightness"}, &floor_value, config::Closed(0, 1));
  range({"floor_tile_m", "range of the floor's checker square"}, &floor_tile_m, config::Closed(0.05, 20));
  range({"wall_value", "range of the walls' brightness"}, &wall_value, config::Closed(0, 1));
}

Eigen::Vector3f ColorTemperatureRgb(double kelvin) {
  const double t = kelvin / 100.0;
  const double r = t <= 66 ? 255.0 : 329.698727446 * std::pow(t - 60, -0.1332047592);
  const double g = t <= 66 ? 99.4708025861 * std::log(t) - 161.1195681661
                           : 288.1221695283 * std::pow(t - 60, -0.0755148492);
  const double b = t >= 66 ? 255.0 : t <= 19 ? 0.0 : 138.5177312231 * std::log(t - 10) - 305.0447927307;
  const auto unit = [](double v) { return static_cast<float>(std::clamp(v / 255.0, 0.0, 1.0)); };
  return {unit(r), unit(g), unit(b)};
}

render::FrameSourceConfig Scenario::SourceConfig() const {
  render::FrameSourceConfig c;
  c.world = world;
  c.sensor = sensor;
  c.frame_rate_hz = frame_rate_hz;
  c.visibility = visibility;
  return c;
}

scoring::CrowdScoringConfig Scenario::CrowdScoring() const {
  scoring::CrowdScoringConfig c = group_scoring;
  const render::Intrinsics k =
      render::Intrinsics::FromFovy(world.camera.fovy_deg, world.camera.width_px, world.camera.height_px);
  c.range_m = render::DepthSensor(sensor, k).Range().max_m;
  if (!std::isfinite(c.range_m)) c.range_m = 8.0;  // ideal: the hall's scale
  // Seed 000 scores within its method's maximum depth (its comparison "set the maximum z
  // distance [of the baseline] to match our method", Sec. 6.1): farther people are not its task.
  c.range_m = std::min(c.range_m,
                       method_configs.Get<perception::crowd_flow::CrowdFlowConfig>(
                           perception::crowd_flow::kMethodName).max_range_m);
  return c;
}

std::string Scenario::AgentsText() const {
  size_t pooled = 0;
  for (const crowds::AgentSpec& a : world.agents) pooled += a.motion == crowds::Motion::kPool;
  std::string s = std::to_string(world.agents.size() - pooled) + " agents";
  if (!world.crowd.flows.empty())
    s += " + " + std::to_string(pooled) + " bodies for " + std::to_string(world.crowd.flows.size()) +
         (world.crowd.flows.size() == 1 ? " flow" : " flows");
  return s;
}

Scenario ParseScenario(const std::string& yaml_text, const std::string& source) {
  config::YamlDocument doc(yaml_text, source);
  Scenario sc;
  sc.source = source;
  Read r;
  r.context.doc = &doc;
  doc.Read([&](Archive& a) { SerializeScenario(a, &sc, &r); });
  Finish(&sc, r, doc);
  FinishCrowd(&sc, r, doc);
  CheckCost(sc, doc);
  return sc;
}

std::vector<config::SchemaRow> ScenarioSchema() {
  Scenario sc;
  Read r;
  return config::DescribeSchema([&](Archive& a) { SerializeScenario(a, &sc, &r); });
}

Scenario LoadScenarioFile(const std::filesystem::path& path) {
  return ParseScenario(ReadFile(path), path.string());
}

const std::string& DefaultScenarioYaml() {
  static const std::string text =
#include "default_scenario.inc"
      ;
  return text;
}

Scenario DefaultScenario() { return ParseScenario(DefaultScenarioYaml(), "<built-in default>"); }

}  // namespace crowdbench::apps

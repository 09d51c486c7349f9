#include "sim/world.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <unordered_map>

#include "common/error.h"
#include "common/geometry.h"
#include "common/rng.h"
#include "crowds/body.h"
#include "crowds/kinds.h"
#include "crowds/spawner.h"

namespace crowdbench::sim {
namespace {

constexpr double kNearPlane_m = 0.05;  // near clip; closer surfaces are not rendered
constexpr double kFarPlane_m = 60.0;
constexpr double kDegToRad = M_PI / 180.0;
constexpr float kSceneIrReflectance = 0.5f;  // hall, pillars, calibration targets
constexpr float kSkinIrReflectance = 0.55f;  // skin reflects near-IR well whatever its tone
// Hair and clothes reflect near-IR at least this well, however dark they look: melanin and most
// textile dyes absorb far less at the Kinect's 830 nm than in the visible. Derived from a real
// Kinect v1 frame (PCL's five_people: every head's top valid, dark hair included, out to 3.1 m;
// black trousers and a navy shirt at 2-3 m measured whole, 0.37 % of the people's pixels lost)
// and the dark-material law (under 0.6 % lost at a return of 3 × min_return = 0.003):
// 0.003 × 3.1² ≈ 0.03.
constexpr float kAgentIrReflectanceMin = 0.03f;
constexpr double kMastRadius_m = 0.025;
constexpr double kMastBehind_m = 0.06;    // mast axis behind the optical centre
/// People farther than this from the robot cannot reach its lane within a frame.
constexpr double kRobotNeighbourhood_m = 6.0;
/// The moving flag: mean velocity over the last kMovingWindow_s above kMovingSpeed_mps.
constexpr double kMovingWindow_s = 1.0;
constexpr double kMovingSpeed_mps = 0.3;

/// Volume of a geom of MuJoCo type `type` with sizes `size` (m³).
double GeomVolume_m3(int type, const mjtNum* size) {
  switch (type) {
    case mjGEOM_SPHERE: return 4.0 / 3.0 * M_PI * size[0] * size[0] * size[0];
    case mjGEOM_CAPSULE:
      return M_PI * size[0] * size[0] * (2.0 * size[1] + 4.0 / 3.0 * size[0]);
    case mjGEOM_ELLIPSOID: return 4.0 / 3.0 * M_PI * size[0] * size[1] * size[2];
    case mjGEOM_CYLINDER: return M_PI * size[0] * size[0] * 2.0 * size[1];
    case mjGEOM_BOX: return 8.0 * size[0] * size[1] * size[2];
    default: return 0.0;
  }
}

// Camera axes in the robot's base frame: forward, right and up.
void CameraAxes(const CameraMount& c, Eigen::Vector3d* forward, Eigen::Vector3d* right,
                Eigen::Vector3d* up) {
  const double yaw = c.yaw_deg * kDegToRad, pitch = c.pitch_deg * kDegToRad;
  *forward = Eigen::Vector3d(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                             std::sin(pitch));
  *right = Eigen::Vector3d(std::sin(yaw), -std::cos(yaw), 0.0);
  *up = right->cross(*forward);
}

/// The robot's body: its base, a mast just behind the sensor, and the sensor's camera.
std::string RobotBodyMjcf(const WorldConfig& c) {
  const robot::Footprint& fp = c.robot.footprint;
  const robot::Pose2 start = c.robot.Start();
  Eigen::Vector3d f, r, u;
  CameraAxes(c.camera, &f, &r, &u);
  std::ostringstream x;
  x.precision(9);
  x << "<body name=\"robot\" mocap=\"true\" pos=\"" << start.p_m.x() << " " << start.p_m.y()
    << " 0\" quat=\"" << std::cos(0.5 * start.theta_rad) << " 0 0 " << std::sin(0.5 * start.theta_rad)
    << "\">\n";
  const double h = fp.height_m;
  if (fp.shape == robot::Shape::kDisc) {
    x << "  <geom name=\"robot_base\" type=\"cylinder\" size=\"" << fp.radius_m << " " << 0.5 * h
      << "\" pos=\"0 0 " << 0.5 * h << "\" rgba=\"0.3 0.32 0.36 1\"/>\n";
  } else {
    x << "  <geom name=\"robot_base\" type=\"box\" size=\"" << 0.5 * fp.length_m << " "
      << 0.5 * fp.width_m << " " << 0.5 * h << "\" pos=\"0 0 " << 0.5 * h
      << "\" rgba=\"0.3 0.32 0.36 1\"/>\n";
  }
  // The mast stands behind the optical centre (against the viewing direction on the floor),
  // so that the sensor does not look down its own mast.
  const double mast_top = c.camera.height_m - 0.05;
  if (mast_top > h + 0.02) {
    const Eigen::Vector2d back = -kMastBehind_m * Eigen::Vector2d(f.x(), f.y()).normalized();
    x << "  <geom name=\"robot_mast\" type=\"cylinder\" size=\"" << kMastRadius_m << " "
      << 0.5 * (mast_top - h) << "\" pos=\"" << c.camera.forward_m + back.x() << " "
      << c.camera.left_m + back.y() << " " << 0.5 * (mast_top + h) << "\" rgba=\"0.5 0.5 0.52 1\"/>\n";
  }
  x << "  <camera name=\"sensor\" pos=\"" << c.camera.forward_m << " " << c.camera.left_m << " "
    << c.camera.height_m << "\" xyaxes=\"" << r.x() << " " << r.y() << " " << r.z() << " " << u.x()
    << " " << u.y() << " " << u.z() << "\" fovy=\"" << c.camera.fovy_deg << "\"/>\n"
    << "</body>\n";
  return x.str();
}

}  // namespace

Eigen::Isometry3d CameraMount::X_BC() const {
  Eigen::Vector3d f, r, u;
  CameraAxes(*this, &f, &r, &u);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = r;
  X.linear().col(1) = -u;
  X.linear().col(2) = f;
  X.translation() = Eigen::Vector3d(forward_m, left_m, height_m);
  return X;
}

std::optional<std::pair<std::string, std::string>> MountOutsideHall(const CameraMount& mount,
                                                                    const robot::Pose2& base,
                                                                    const scenes::HallConfig& hall) {
  using Problem = std::pair<std::string, std::string>;
  if (!hall.Inside(base.p_m)) {
    return Problem("robot.position_m",
                   config::Xy(base.p_m) + " lies outside the hall " + config::Xy(hall.min_m) + " to " + config::Xy(hall.max_m));
  }
  const Eigen::Vector2d eye = (base.X_WB() * mount.X_BC()).translation().head<2>();
  const std::string offset_key = std::abs(mount.forward_m) >= std::abs(mount.left_m) ? "sensor.forward_m"
                                                                                     : "sensor.left_m";
  if (!hall.Inside(eye)) {
    return Problem(offset_key, "puts the sensor at " + config::Xy(eye) + ", outside the hall " +
                                   config::Xy(hall.min_m) + " to " + config::Xy(hall.max_m) + " (inside a wall)");
  }
  const std::string inside_key = mount.forward_m == 0 && mount.left_m == 0 ? "robot.position_m" : offset_key;
  for (const scenes::Pillar& p : hall.pillars) {
    if ((eye - p.center_m).norm() < p.radius_m) {
      return Problem(inside_key, "puts the sensor at " + config::Xy(eye) + ", inside the pillar at " +
                                     config::Xy(p.center_m));
    }
  }
  for (const scenes::WallPiece& w : scenes::InnerWallPieces(hall)) {
    if (SegmentPointDistance(w.a_m, w.b_m, eye) < 0.5 * w.thickness_m && mount.height_m < w.height_m) {
      return Problem(inside_key, "puts the sensor at " + config::Xy(eye) + ", inside the wall from " +
                                     config::Xy(w.a_m) + " to " + config::Xy(w.b_m));
    }
  }
  for (const scenes::Obstacle& o : hall.obstacles) {
    if (PointInPolygon(o.Outline(), eye) && mount.height_m < o.height_m) {
      return Problem(inside_key, "puts the sensor at " + config::Xy(eye) + ", inside the obstacle at " +
                                     config::Xy(o.Outline().front()));
    }
  }
  if (mount.height_m >= hall.wall_height_m) {
    return Problem("sensor.height_m", config::Num(mount.height_m) +
                                          " is not below the hall's wall_height_m " +
                                          config::Num(hall.wall_height_m));
  }
  return std::nullopt;
}

std::string BuildMjcf(const WorldConfig& c) {
  config::ValidateOrThrow(c.camera);
  config::ValidateOrThrow(c.robot);
  const scenes::MjcfFragments hall = scenes::HallMjcf(c.hall);
  if (const auto problem = MountOutsideHall(c.camera, c.robot.Start(), c.hall)) {
    CB_FAIL_KEY(problem->first, problem->second);
  }
  const double extent = scenes::HallExtent(c.hall);
  const Eigen::Vector2d mid = 0.5 * (c.hall.min_m + c.hall.max_m);
  std::ostringstream x;
  x.precision(9);
  x << "<mujoco model=\"crowdbench\">\n"
    << "<compiler angle=\"radian\"/>\n"
    // Motion is kinematic: no contacts, no dynamics beyond kinematics.
    << "<option><flag contact=\"disable\" gravity=\"disable\"/></option>\n"
    // Pinned: MuJoCo would otherwise derive extent from the geoms, and the depth
    // linearisation (znear, zfar are relative to it) would change with the crowd.
    << "<statistic extent=\"" << extent << "\" center=\"" << mid.x() << " " << mid.y()
    << " 1\"/>\n"
    << "<visual>\n"
    << "  <global offwidth=\"" << c.camera.width_px << "\" offheight=\"" << c.camera.height_px
    << "\"/>\n"
    << "  <quality shadowsize=\"" << (c.hall.shadows ? 4096 : 0) << "\" offsamples=\""
    << c.quality.offsamples << "\" numslices=\"" << c.quality.numslices << "\" numstacks=\""
    << c.quality.numstacks << "\"/>\n"
    << "  <map znear=\"" << kNearPlane_m / extent << "\" zfar=\"" << kFarPlane_m / extent
    << "\"/>\n"
    << "  <headlight ambient=\"" << c.hall.look.ambient_rgb.x() << " " << c.hall.look.ambient_rgb.y()
    << " " << c.hall.look.ambient_rgb.z() << "\" diffuse=\"" << c.hall.look.headlight_rgb.x() << " "
    << c.hall.look.headlight_rgb.y() << " " << c.hall.look.headlight_rgb.z()
    << "\" specular=\"0 0 0\"/>\n"
    << "</visual>\n"
    << "<asset>\n"
    << hall.assets << crowds::BodyAssetsMjcf() << "</asset>\n"
    << "<worldbody>\n"
    << hall.worldbody << RobotBodyMjcf(c) << c.extra_worldbody;
  for (const crowds::AgentSpec& a : c.agents) x << crowds::AgentBodyMjcf(a);
  x << "</worldbody>\n</mujoco>\n";
  return x.str();
}

void AddHallGeometry(const scenes::HallConfig& hall, crowds::CrowdConfig* crowd) {
  crowd->walkable_min_m = hall.min_m;
  crowd->walkable_max_m = hall.max_m;
  for (const scenes::Pillar& p : hall.pillars) crowd->obstacles.push_back({p.center_m, p.radius_m});
  auto add = [crowd](const scenes::WallPiece& p) {
    crowd->walls.push_back({p.a_m, p.b_m, 0.5 * p.thickness_m});
  };
  for (const scenes::WallPiece& p : scenes::InnerWallPieces(hall)) add(p);
  for (const scenes::Obstacle& o : hall.obstacles) {
    for (const scenes::WallPiece& p : scenes::EdgePieces(o)) add(p);
    crowd->solids.push_back(o.Outline());
  }
}

World::World(const WorldConfig& config) : config_(config) {
  InstallMujocoErrorHandlers();
  std::unordered_map<int, int> seen;
  for (size_t i = 0; i < config_.agents.size(); ++i) {
    CB_CHECK(seen.emplace(config_.agents[i].id, static_cast<int>(i)).second,
             "agent id " << config_.agents[i].id << " is used twice");
  }
  mjcf_ = BuildMjcf(config_);
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  CB_CHECK(mj_makeEmptyFileVFS(vfs.get(), "scene.xml", static_cast<int>(mjcf_.size())) == 0,
           "MuJoCo VFS is full");
  const int file = mj_findFileVFS(vfs.get(), "scene.xml");
  std::memcpy(vfs->filedata[file], mjcf_.data(), mjcf_.size());
  char err[1024] = "";
  model_ = mj_loadXML("scene.xml", vfs.get(), err, sizeof err);
  mj_deleteVFS(vfs.get());
  CB_CHECK(model_ != nullptr, "cannot build the MuJoCo model: " << err);
  data_ = mj_makeData(model_);
  camera_id_ = mj_name2id(model_, mjOBJ_CAMERA, "sensor");

  crowds::CrowdConfig crowd = config_.crowd;
  AddHallGeometry(config_.hall, &crowd);
  robot_ = std::make_unique<robot::Robot>(config_.robot);
  odometry_ = std::make_unique<robot::Odometry>(robot_->pose(), config_.robot.odometry,
                                                config_.odometry_seed);
  for (const robot::Disc& d : robot_->Discs()) crowd.robot.push_back({d.center_m, d.radius_m});
  const int robot_body = mj_name2id(model_, mjOBJ_BODY, "robot");
  CB_CHECK(robot_body >= 0 && model_->body_mocapid[robot_body] >= 0, "robot body missing");
  robot_mocap_ = model_->body_mocapid[robot_body];
  crowd_ = std::make_unique<crowds::Crowd>(config_.agents, std::move(crowd), config_.crowd_seed);
  std::unordered_map<int, int> root_agent;  // root body id → agent index
  for (size_t i = 0; i < config_.agents.size(); ++i) {
    const std::string name = "agent" + std::to_string(config_.agents[i].id);
    const int body = mj_name2id(model_, mjOBJ_BODY, name.c_str());
    CB_CHECK(body >= 0 && model_->body_mocapid[body] >= 0, "agent body " << name << " missing");
    agent_mocap_.push_back(model_->body_mocapid[body]);
    // The body's hinges are consecutive in qpos (MuJoCo numbers joints depth first).
    int first_joint = -1, joints = 0;
    for (int j = 0; j < model_->njnt; ++j) {
      if (model_->body_rootid[model_->jnt_bodyid[j]] != body) continue;
      if (first_joint < 0) first_joint = j;
      ++joints;
    }
    CB_CHECK(joints == crowds::JointCount(config_.agents[i]),
             "agent body " << name << " has " << joints << " joints, its kind and pose "
                           << crowds::JointCount(config_.agents[i]));
    agent_qpos_.push_back(first_joint >= 0 ? model_->jnt_qposadr[first_joint] : 0);
    root_agent[body] = static_cast<int>(i);
    agent_body_.push_back(body);
    shown_id_.push_back(config_.agents[i].id);
    shown_look_.push_back(config_.agents[i].appearance);
    // Each person's head and torso geoms (crowds/body.cc names them; the seated person of a
    // push_wheelchair is "seated_").
    std::vector<PersonGeoms> people;
    for (const char* who : {"", "seated_"}) {
      PersonGeoms g;
      const std::string prefix = name + "_" + who;
      g.head = mj_name2id(model_, mjOBJ_GEOM, (prefix + "head").c_str());
      g.torso = mj_name2id(model_, mjOBJ_GEOM, (prefix + "torso").c_str());
      if (g.head >= 0 && g.torso >= 0) people.push_back(g);
    }
    CB_CHECK(static_cast<int>(people.size()) == crowds::Profile(config_.agents[i].kind).persons,
             "agent body " << name << " has " << people.size() << " people's heads and torsos");
    person_geoms_.push_back(std::move(people));
  }
  agent_geoms_.resize(config_.agents.size());
  recent_.resize(config_.agents.size());
  geom_agent_.assign(model_->ngeom, -1);
  geom_hides_.assign(model_->ngeom, Hides::kAlways);
  for (int g = 0; g < model_->ngeom; ++g) {
    auto it = root_agent.find(model_->body_rootid[model_->geom_bodyid[g]]);
    if (it != root_agent.end()) geom_agent_[g] = it->second, agent_geoms_[it->second].push_back(g);
    const char* name = mj_id2name(model_, mjOBJ_GEOM, g);
    const std::string n = name ? name : "";
    if (n == "floor") geom_hides_[g] = Hides::kNever;
    if (n.rfind("wall_", 0) == 0) geom_hides_[g] = Hides::kWhenAgentsOutside;
  }
  geom_ir_fixed_.assign(model_->ngeom, kSceneIrReflectance);
  for (int g = 0; g < model_->ngeom; ++g) {
    const int a = geom_agent_[g];
    if (a < 0) continue;
    const float* rgba = model_->geom_rgba + 4 * g;
    const int mat = model_->geom_matid[g];
    const char* mat_name = mat >= 0 ? mj_id2name(model_, mjOBJ_MATERIAL, mat) : nullptr;
    const std::string m = mat_name ? mat_name : "";
    const Eigen::Vector3f& skin = shown_look_[a].skin_rgb;
    if (m == "aid_black") geom_ir_fixed_[g] = 0.05f;
    else if (m == "aid_fabric") geom_ir_fixed_[g] = 0.12f;
    else if (m == "aid_metal") geom_ir_fixed_[g] = 0.5f;
    else if ((Eigen::Vector3f(rgba[0], rgba[1], rgba[2]) - skin).cwiseAbs().maxCoeff() < 2e-3f)
      geom_ir_fixed_[g] = kSkinIrReflectance;
    else geom_ir_fixed_[g] = -1.0f;  // dyed: follows its colour when the body is re-dressed
  }
  WritePoses();
  RecordRecentPositions();
}

World::~World() {
  if (data_) mj_deleteData(data_);
  if (model_) mj_deleteModel(model_);
}

void World::Advance(double dt_s) {
  // The robot drives first (seeing the people where they are), the crowd then steps around
  // the robot's path, and the odometry takes the robot's true increment.
  const robot::Pose2 before = robot_->pose();
  robot_->Step(dt_s, PeopleNearRobot(), RobotAgentPosition());
  std::vector<crowds::CrowdConfig::Circle> discs;
  for (const robot::Disc& d : robot_->Discs()) discs.push_back({d.center_m, d.radius_m});
  crowd_->MoveRobot(std::move(discs));
  crowd_->Advance(dt_s);
  odometry_->Integrate(before, robot_->pose());
  WritePoses();
  RecordRecentPositions();
}

void World::RecordRecentPositions() {
  const auto& states = crowd_->states();
  for (size_t i = 0; i < states.size(); ++i) {
    auto& recent = recent_[i];
    if (!states[i].active || shown_id_[i] != states[i].id) recent.clear();
    if (!states[i].active) continue;
    recent.emplace_back(crowd_->time_s(), states[i].p_W);
    // Keep one sample at least the window old, and everything after it.
    while (recent.size() > 2 && crowd_->time_s() - recent[1].first >= kMovingWindow_s - 1e-9)
      recent.erase(recent.begin());
  }
}

void World::FillBodyTruth(size_t i, AgentTruth* a) const {
  const crowds::AgentState& s = crowd_->states()[i];
  const auto& recent = recent_[i];
  if (recent.size() >= 2 && recent.back().first - recent.front().first >= kMovingWindow_s - 1e-9) {
    const double dt = recent.back().first - recent.front().first;
    a->moving = (recent.back().second - recent.front().second).norm() / dt > kMovingSpeed_mps;
  } else {
    a->moving = s.v_W.norm() > kMovingSpeed_mps;  // the first second: the speed now
  }
  auto xpos = [&](int g) {
    return Eigen::Vector3d(data_->geom_xpos[3 * g], data_->geom_xpos[3 * g + 1], data_->geom_xpos[3 * g + 2]);
  };
  for (const PersonGeoms& g : person_geoms_[i]) {
    PersonTruth p;
    p.head_W = xpos(g.head);
    // The hair cap reaches 1.04 head radii above the head's centre (crowds/body.cc HeadMjcf).
    p.head_top_W = p.head_W + Eigen::Vector3d(0, 0, 1.045 * model_->geom_size[3 * g.head]);
    p.torso_W = xpos(g.torso);
    p.feet_W = p.torso_W.head<2>();
    p.pose = crowds::PoseLabel(config_.agents[i], a->moving, !a->people.empty());
    a->people.push_back(p);
  }
  a->head_W = a->people.front().head_W;
  double volume = 0.0;
  Eigen::Vector3d sum(0, 0, 0);
  for (int g : agent_geoms_[i]) {
    const double v = GeomVolume_m3(model_->geom_type[g], model_->geom_size + 3 * g);
    volume += v;
    sum += v * xpos(g);
  }
  a->centroid_W = volume > 0 ? Eigen::Vector3d(sum / volume) : Eigen::Vector3d(s.p_W.x(), s.p_W.y(), 0.0);
  a->match_W = a->centroid_W.head<2>();
}

std::vector<robot::Disc> World::PeopleNearRobot() const {
  std::vector<robot::Disc> people;
  const auto& states = crowd_->states();
  for (size_t i = 0; i < states.size(); ++i) {
    if (!states[i].active || (states[i].p_W - robot_->pose().p_m).norm() > kRobotNeighbourhood_m) continue;
    for (const auto& [c, r] : crowd_->FootprintDiscs(static_cast<int>(i))) people.push_back({c, r});
  }
  return people;
}

std::optional<Eigen::Vector2d> World::RobotAgentPosition() const {
  if (!config_.robot.agent) return std::nullopt;
  for (const crowds::AgentState& s : crowd_->states()) {
    if (s.active && s.id == *config_.robot.agent) return s.p_W;
  }
  return std::nullopt;
}

void World::WritePoses() {
  const auto& states = crowd_->states();
  for (size_t i = 0; i < states.size(); ++i) {
    const crowds::AgentState& s = states[i];
    // A pooled body that carries a new arrival gets new clothes (its pattern and size stay).
    if (s.active && s.id != shown_id_[i]) {
      Rng rng(StreamSeed(config_.crowd_seed, "arrival.appearance") ^ Mix64(static_cast<uint64_t>(s.id)));
      crowds::Appearance look = crowds::RandomAppearance(rng);
      look.pattern = shown_look_[i].pattern;
      Recolour(i, look);
      shown_id_[i] = s.id;
    }
    mjtNum* pos = data_->mocap_pos + 3 * agent_mocap_[i];
    mjtNum* quat = data_->mocap_quat + 4 * agent_mocap_[i];
    pos[0] = s.p_W.x();
    pos[1] = s.p_W.y();
    pos[2] = 0.0;
    if (!s.active) {
      // A pooled body between agents waits far below the floor: outside the view frustum
      // and past the far plane, so no pass draws it.
      pos[0] = config_.robot.position_m.x();
      pos[1] = config_.robot.position_m.y();
      pos[2] = -10.0 * kFarPlane_m;
    }
    quat[0] = std::cos(0.5 * s.heading_rad);
    quat[1] = 0.0;
    quat[2] = 0.0;
    quat[3] = std::sin(0.5 * s.heading_rad);
    crowds::PoseJoints(config_.agents[i], s, crowd_->time_s(), data_->qpos + agent_qpos_[i]);
  }
  agents_inside_hall_ = true;
  for (size_t i = 0; i < states.size(); ++i) {
    if (!states[i].active) continue;
    const double r = crowds::FootprintBoundRadius(config_.agents[i].kind,
                                                  config_.agents[i].height_m) + 0.2;  // + arm swing
    const Eigen::Vector2d& p = states[i].p_W;
    if ((p.array() - r < config_.hall.min_m.array()).any() ||
        (p.array() + r > config_.hall.max_m.array()).any())
      agents_inside_hall_ = false;
  }
  const robot::Pose2& base = robot_->pose();
  mjtNum* robot_pos = data_->mocap_pos + 3 * robot_mocap_;
  mjtNum* robot_quat = data_->mocap_quat + 4 * robot_mocap_;
  robot_pos[0] = base.p_m.x(), robot_pos[1] = base.p_m.y(), robot_pos[2] = 0.0;
  robot_quat[0] = std::cos(0.5 * base.theta_rad), robot_quat[1] = 0.0, robot_quat[2] = 0.0;
  robot_quat[3] = std::sin(0.5 * base.theta_rad);
  data_->time = crowd_->time_s();
  mj_kinematics(model_, data_);
  mj_camlight(model_, data_);
}

// Geoms wear the colour of one appearance slot (shirt, trousers, skin, hair): a geom whose
// colour is the old slot's takes the new one. Aids and the seated person keep theirs.
void World::Recolour(size_t agent, const crowds::Appearance& look) {
  const crowds::Appearance& old = shown_look_[agent];
  const std::pair<const Eigen::Vector3f*, const Eigen::Vector3f*> slots[] = {
      {&old.shirt_rgb, &look.shirt_rgb}, {&old.trousers_rgb, &look.trousers_rgb},
      {&old.skin_rgb, &look.skin_rgb}, {&old.hair_rgb, &look.hair_rgb}};
  for (int g = 0; g < model_->ngeom; ++g) {
    if (model_->body_rootid[model_->geom_bodyid[g]] != agent_body_[agent]) continue;
    float* rgba = model_->geom_rgba + 4 * g;
    for (const auto& [from, to] : slots) {
      if (std::abs(rgba[0] - from->x()) < 2e-3f && std::abs(rgba[1] - from->y()) < 2e-3f &&
          std::abs(rgba[2] - from->z()) < 2e-3f) {
        rgba[0] = to->x(), rgba[1] = to->y(), rgba[2] = to->z();
        break;
      }
    }
  }
  shown_look_[agent] = look;
}

RobotTruth World::RobotTruthNow() const {
  RobotTruth r;
  r.pose_W = {robot_->pose().p_m, robot_->pose().theta_rad};
  r.odometry_W = {odometry_->pose().p_m, odometry_->pose().theta_rad};
  r.speed_mps = robot_->speed_mps();
  r.odometer_m = robot_->odometer_m();
  r.blocked = robot_->blocked();
  const robot::Footprint& fp = config_.robot.footprint;
  const auto& states = crowd_->states();
  for (size_t i = 0; i < states.size(); ++i) {
    if (!states[i].active) continue;
    for (const auto& [c, radius] : crowd_->FootprintDiscs(static_cast<int>(i))) {
      const Eigen::Vector2d q = Eigen::Rotation2Dd(-r.pose_W.theta_rad) * (c - r.pose_W.p_m);
      const double gap = fp.Distance_m(q) - radius;
      if (gap < r.clearance_m) r.clearance_m = gap, r.nearest_agent_id = states[i].id;
    }
  }
  return r;
}

float World::GeomIrReflectance(int g) const {
  if (geom_ir_fixed_[g] >= 0.0f) return geom_ir_fixed_[g];
  // Linear luminance of the (sRGB-encoded) colour: a proxy for how dyes reflect near-IR.
  const float* c = model_->geom_rgba + 4 * g;
  auto lin = [](float v) { return std::pow(std::clamp(v, 0.0f, 1.0f), 2.2f); };
  const float luminance = 0.2126f * lin(c[0]) + 0.7152f * lin(c[1]) + 0.0722f * lin(c[2]);
  return geom_agent_[g] >= 0 ? std::max(luminance, kAgentIrReflectanceMin) : luminance;
}

bool World::GeomIsHair(int g) const {
  if (geom_ir_fixed_[g] >= 0.0f) return false;
  const int a = geom_agent_[g];
  const float* c = model_->geom_rgba + 4 * g;
  return a >= 0 && (Eigen::Vector3f(c[0], c[1], c[2]) - shown_look_[a].hair_rgb).cwiseAbs().maxCoeff() < 2e-3f;
}

TruthFrame World::Truth(int frame_index) const {
  TruthFrame t;
  t.index = frame_index;
  t.t_s = crowd_->time_s();
  const crowds::FootprintOverlap overlap = crowd_->Overlap();
  t.overlapping_pairs = overlap.pairs;
  t.max_overlap_m = overlap.max_depth_m;
  for (const crowds::DensityControl& d : config_.crowd.density) {
    t.density_ppm2.push_back(crowd_->Density(d.region));
    t.density_target_ppm2.push_back(d.TargetAt(t.t_s));
  }
  t.robot = RobotTruthNow();
  const Eigen::Isometry3d X_CW = X_WC().inverse();
  const auto& states = crowd_->states();
  for (size_t i = 0; i < states.size(); ++i) {
    const crowds::AgentState& s = states[i];
    AgentTruth a;
    a.id = s.id;
    a.kind = std::string(crowds::KindName(s.kind));
    a.seed_class = std::string(crowds::Profile(s.kind).seed_class);
    a.persons = crowds::Profile(s.kind).persons;
    a.active = s.active;
    a.group_id = s.group_id;
    a.heading_rad = s.heading_rad;
    a.p_W = s.p_W;
    a.v_W = s.v_W;
    FillBodyTruth(i, &a);
    a.centroid_depth_m = (X_CW * a.centroid_W).z();
    t.agents.push_back(std::move(a));
  }
  return t;
}

}  // namespace crowdbench::sim

#pragma once
// The simulated world: one MuJoCo model built from the hall, the agents and the sensor mount.
//
// Inputs: WorldConfig (fixed at construction). State: mjData, the motion model's time.
// Outputs per step: agent states, mocap poses and joint angles written into mjData with
// kinematics run (ready for rendering), and the kinematic ground truth (TruthFrame).
// MuJoCo 2.2.2 has no model-editing API, so the MJCF is generated as text and loaded from a VFS.

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/config.h"

#include "crowds/agent.h"
#include "crowds/crowd.h"
#include "robot/robot.h"
#include "scenes/hall.h"
#include "sim/ground_truth.h"

namespace crowdbench::sim {

/// Where the sensor sits on the robot: the extrinsic calibration, in the robot's base frame B
/// (x forward, y left, z up, on the floor under the footprint centre). Yaw 0 looks along the
/// robot's heading; pitch < 0 looks down. The image's size and field of view come with it.
struct CameraMount {
  double height_m = 1.2;
  double forward_m = 0.0;
  double left_m = 0.0;
  double yaw_deg = 0.0;
  double pitch_deg = -10.0;
  double fovy_deg = 45.6;  ///< Kinect v1: fy ≈ 571 px at 480 rows.
  int width_px = 640;
  int height_px = 480;

  /// Pose of the optical frame C (x right, y down, z forward) in the base frame B.
  Eigen::Isometry3d X_BC() const;

  void Serialize(config::Archive& a) {
    a.Visit({"height_m", "height of the optical centre above the floor"}, &height_m,
            config::OpenClosed(0.05, 5));
    a.Visit({"forward_m", "optical centre ahead of the robot's footprint centre"}, &forward_m,
            config::Closed(-2, 2));
    a.Visit({"left_m", "optical centre left of the robot's footprint centre"}, &left_m,
            config::Closed(-2, 2));
    a.Visit({"yaw_deg", "viewing direction, from the robot's heading towards its left"}, &yaw_deg,
            config::Closed(-360, 360));
    a.Visit({"pitch_deg", "tilt; negative looks down"}, &pitch_deg, config::Closed(-89, 89));
    a.Visit({"fovy_deg", "vertical field of view (square pixels, centred principal point)"},
            &fovy_deg, config::Closed(10, 120));
    a.Visit({"width_px", "image width"}, &width_px, config::IntRange{16, 4096});
    a.Visit({"height_px", "image height"}, &height_px, config::IntRange{16, 4096});
  }
};

/// Why the sensor, mounted on a robot at `base`, does not sit inside the hall below the top of
/// its walls and outside the pillars, as (key, message; the key is "robot.<key>" or
/// "sensor.<key>"), or nullopt when it does.
std::optional<std::pair<std::string, std::string>> MountOutsideHall(const CameraMount& mount,
                                                                    const robot::Pose2& base,
                                                                    const scenes::HallConfig& hall);

/// The hall as the crowd sees it: walkable_min_m / max_m, the pillars as obstacles, the inner
/// walls' pieces (doors cut out) and the obstacles' edges as walls (scenes::kObstacleEdge_m
/// thick), the obstacles' outlines as solids (a box as its 4 corners). The one conversion of
/// scenes' geometry into the crowd's.
void AddHallGeometry(const scenes::HallConfig& hall, crowds::CrowdConfig* crowd);

/// Renderer tessellation and sampling, baked into the model's <visual><quality>.
/// The defaults trade curvature for speed on a CPU rasteriser (MuJoCo defaults: 4, 28, 16).
struct RenderQuality {
  int offsamples = 0;
  int numslices = 12;
  int numstacks = 6;

  void Serialize(config::Archive& a) {
    a.Visit({"offsamples", "multisampling of the offscreen buffer"}, &offsamples,
            config::IntRange{0, 16});
    a.Visit({"numslices", "slices of curved primitives (MuJoCo's default 28)"}, &numslices,
            config::IntRange{4, 64});
    a.Visit({"numstacks", "stacks of curved primitives (MuJoCo's default 16)"}, &numstacks,
            config::IntRange{2, 64});
  }
};

struct WorldConfig {
  scenes::HallConfig hall;
  /// One body per spec: explicit agents, spawned ones and the flows' pooled bodies.
  std::vector<crowds::AgentSpec> agents;
  /// Groups, events, flows and density control; walkable area and obstacles are filled in
  /// from the hall by the World.
  crowds::CrowdConfig crowd;
  uint64_t crowd_seed = 1;
  /// The robot that carries the sensor; people walk around it.
  robot::RobotConfig robot;
  uint64_t odometry_seed = 1;
  CameraMount camera;
  RenderQuality quality;
  /// Extra <worldbody> MJCF (calibration targets in tests and sensor checks).
  std::string extra_worldbody;
};

class World {
 public:
  /// @throws Error if the MJCF does not load (the message carries MuJoCo's).
  explicit World(const WorldConfig& config);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const mjModel* model() const { return model_; }
  mjData* data() { return data_; }
  const std::string& mjcf() const { return mjcf_; }
  int camera_id() const { return camera_id_; }
  const CameraMount& camera() const { return config_.camera; }
  const robot::Robot& robot() const { return *robot_; }
  /// The sensor's true pose now (the renders are made from it; ground truth).
  Eigen::Isometry3d X_WC() const { return robot_->pose().X_WB() * config_.camera.X_BC(); }
  /// The sensor's pose as the robot believes it: its odometry pose and the extrinsic (all a
  /// perception method is given).
  Eigen::Isometry3d OdometryX_WC() const { return odometry_->pose().X_WB() * config_.camera.X_BC(); }
  const robot::Odometry& odometry() const { return *odometry_; }
  double time_s() const { return crowd_->time_s(); }

  /// Advances the crowd by dt_s and updates the model's poses and kinematics.
  void Advance(double dt_s);

  const std::vector<crowds::AgentSpec>& agent_specs() const { return config_.agents; }
  const std::vector<crowds::AgentState>& agent_states() const { return crowd_->states(); }
  const crowds::Crowd& crowd() const { return *crowd_; }
  /// Index into agent_states() of the agent owning `geom_id`, or -1 for the static scene.
  int AgentOfGeom(int geom_id) const { return geom_agent_[geom_id]; }
  /// Whether a geom may stand between the sensor and an agent now. Never the floor (sensor and
  /// agents are above it); the walls only while some agent's footprint leaves the hall (the
  /// sensor is inside it, checked at construction). Id passes leave out the rest: they change
  /// no agent pixel.
  bool GeomCanHideAgents(int geom_id) const {
    return geom_hides_[geom_id] == Hides::kAlways ||
           (geom_hides_[geom_id] == Hides::kWhenAgentsOutside && !agents_inside_hall_);
  }

  /// Near-infrared reflectance in [0, 1] of a geom as it is dressed now (what the depth sensor's
  /// IR light sees; docs/sensor.md): skin 0.55; clothes and hair the linear luminance of their
  /// colour, at least 0.03 (dyes and melanin absorb less in the near-IR); the aids' black and
  /// fabric parts 0.05 and 0.12, metal 0.5; the hall and calibration targets 0.5.
  float GeomIrReflectance(int geom_id) const;
  /// Whether a geom is an agent's hair as dressed now: IR light scatters inside it, which blurs a
  /// structured-light pattern (the sensor's speckle holes, docs/sensor.md).
  bool GeomIsHair(int geom_id) const;

  /// Kinematic ground truth of the current instant (image fields left empty). One row per
  /// body, in spec order; rows of pooled bodies without an agent have active = false.
  TruthFrame Truth(int frame_index) const;
  /// The robot's part of it.
  RobotTruth RobotTruthNow() const;

 private:
  void WritePoses();
  /// Footprint discs of the people within reach of the robot, for its safety stop.
  std::vector<robot::Disc> PeopleNearRobot() const;
  /// Where the person the robot guides or follows is now (nullopt: none, or not in the scene).
  std::optional<Eigen::Vector2d> RobotAgentPosition() const;
  void Recolour(size_t agent, const crowds::Appearance& look);
  WorldConfig config_;
  std::string mjcf_;
  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  int camera_id_ = -1;
  std::unique_ptr<crowds::Crowd> crowd_;
  std::unique_ptr<robot::Robot> robot_;
  std::unique_ptr<robot::Odometry> odometry_;
  int robot_mocap_ = -1;
  std::vector<int> agent_mocap_;      // per agent: mocap index
  std::vector<int> agent_qpos_;       // per agent: first qpos address of its joints
  std::vector<int> agent_body_;       // per agent: root body id
  std::vector<int> shown_id_;         // per agent: id of the person its body shows
  struct PersonGeoms {
    int head = -1, torso = -1;
  };
  std::vector<std::vector<PersonGeoms>> person_geoms_;  // per agent, per person
  std::vector<std::vector<int>> agent_geoms_;           // per agent: its geoms
  /// Per agent: (time, position) at each frame of the last second, for the moving flag.
  std::vector<std::vector<std::pair<double, Eigen::Vector2d>>> recent_;
  void RecordRecentPositions();
  void FillBodyTruth(size_t agent, AgentTruth* a) const;
  std::vector<crowds::Appearance> shown_look_;  // per agent: the colours its body wears now
  std::vector<int> geom_agent_;       // per geom: agent index or -1
  enum class Hides : uint8_t { kNever, kWhenAgentsOutside, kAlways };
  std::vector<Hides> geom_hides_;     // per geom: may it stand between the sensor and an agent
  std::vector<float> geom_ir_fixed_;  // per geom: fixed IR reflectance, or < 0 (from its colour)
  bool agents_inside_hall_ = true;
};

/// The MJCF text of a world, for inspection (`crowdbench run` writes it as scene.xml).
std::string BuildMjcf(const WorldConfig& config);

}  // namespace crowdbench::sim

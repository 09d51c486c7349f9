#pragma once
// Exact ground truth of one frame: every agent in the world, whether or not the sensor sees it.
// Positions and velocities come from the motion model (never from differencing); the image
// fields (visible_px, unoccluded_px, silhouette_px, visibility, box, valid_depth_px) are filled
// from the renders of the same frame by render::FrameSource. Definitions: docs/ground_truth.md.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace crowdbench::sim {

/// Pixel box, inclusive corners; empty when x1 < x0.
struct BoxPx {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
  bool empty() const { return x1 < x0 || y1 < y0; }
};

/// One person of an agent (a push_wheelchair has two: the pusher first, then the seated person),
/// read off the posed body: docs/ground_truth.md.
struct PersonTruth {
  Eigen::Vector3d head_W{0, 0, 0};      ///< Centre of the head sphere.
  Eigen::Vector3d head_top_W{0, 0, 0};  ///< Top of the head (hair included).
  Eigen::Vector3d torso_W{0, 0, 0};     ///< Centre of the torso.
  Eigen::Vector2d feet_W{0, 0};         ///< On the floor under the torso centre.
  /// What the person does: a pose name, "walking", "standing", or the aid (crowds::PoseLabel).
  std::string pose;
};

struct AgentTruth {
  int id = 0;
  bool active = true;      ///< False: a pooled body with no agent now (not in the scene).
  std::string kind;        ///< Agent kind: "person", "child", "wheelchair", …
  std::string seed_class;  ///< Its seed 001 class: person, wheelchair, push_wheelchair, …
  int persons = 1;         ///< People in the agent (push_wheelchair: 2).
  int group_id = -1;       ///< Motion model's group; -1 = alone.
  double heading_rad = 0.0;  ///< Facing direction on the floor.
  Eigen::Vector2d p_W{0, 0};         ///< Footprint centre on the floor (m).
  Eigen::Vector2d v_W{0, 0};         ///< Velocity on the floor (m/s).
  bool moving = false;  ///< Moving: mean speed over the last 1 s above 0.3 m/s (docs/ground_truth.md).
  std::vector<PersonTruth> people;   ///< Per person (persons of them).
  Eigen::Vector3d head_W{0, 0, 0};   ///< The first person's head centre (people[0].head_W).
  /// Centroid of the whole posed body, people and aid (the geoms' volumes, uniform density).
  Eigen::Vector3d centroid_W{0, 0, 0};
  /// Where detections are matched to it on the floor: the centroid's foot point (seed 001
  /// labels the whole person-with-aid; docs/ground_truth.md).
  Eigen::Vector2d match_W{0, 0};
  double centroid_depth_m = 0.0;     ///< Planar depth (camera z) of centroid_W; ≤ 0: behind.
  int visible_px = 0;     ///< Pixels of the agent in the full segmentation render.
  int unoccluded_px = 0;  ///< Pixels it would cover inside the image with nothing in front.
  int silhouette_px = 0;  ///< Its whole silhouette, inside and outside the image, at image scale.
  /// visible_px / silhouette_px: the share of the agent the sensor sees (0 when out of view;
  /// -1 when silhouettes were not computed).
  double visibility = 0.0;
  bool truncated = false;   ///< Part of the silhouette lies outside the image.
  BoxPx box;                ///< Bounding box of the visible pixels.
  /// Amodal box: of the whole silhouette as if nothing stood in front, not clipped to the image
  /// (empty when silhouettes were not computed or it is out of view).
  BoxPx amodal_box;
  /// Centroid of the visible surface: the mean of its visible pixels' points (noise-free depth),
  /// in W; valid when visible_px > 0.
  Eigen::Vector3d visible_centroid_W{0, 0, 0};
  int valid_depth_px = 0;   ///< Visible pixels where the depth sensor gives a valid value.
};

/// A pose on the floor (m, rad from +x towards +y).
struct FloorPose {
  Eigen::Vector2d p_m{0, 0};
  double theta_rad = 0.0;
};

/// The robot that carries the sensor.
struct RobotTruth {
  FloorPose pose_W;      ///< Its true pose (the renders are made from it).
  FloorPose odometry_W;  ///< The pose its odometry gives (what perception is told).
  double speed_mps = 0.0;
  double odometer_m = 0.0;  ///< Distance driven so far.
  bool blocked = false;     ///< Waited for someone in its way during the last step.
  /// Smallest gap between its footprint and any person's (m; negative: overlap), and whose.
  double clearance_m = 1e9;
  int nearest_agent_id = -1;
};

struct TruthFrame {
  int index = 0;
  double t_s = 0.0;
  RobotTruth robot;
  std::vector<AgentTruth> agents;  ///< One per body (see AgentTruth::active).
  /// Persons per m² in each density-controlled region (scenario order) and its target now.
  std::vector<double> density_ppm2, density_target_ppm2;
  int overlapping_pairs = 0;       ///< Agent pairs whose footprints overlap by more than 1 mm.
  double max_overlap_m = 0.0;      ///< Deepest footprint overlap (m).
};

}  // namespace crowdbench::sim

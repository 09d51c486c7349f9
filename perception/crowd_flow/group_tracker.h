#pragma once
// Groups from frame to frame, with their splits and merges (seed 000, Sec. 1.4 contribution 1:
// "identify groups of coherent motion and detect splits and merges in these groups"; Sec. 3.3;
// Fig. 9a–c). The paper shows the events but not the association rule; this is the bench's.
//
// Input:  per frame, its time t_s and the groups DBSCAN found (Sec. 3.3): centroid, mean velocity
//         and member points, all on the ground plane in one fixed frame G (metres, m/s).
// Output: a track id per group and the events of the frame, each stamped with the frame's time
//         (the first frame at which the new configuration is seen).
//
// Association: a group of the previous frame is moved by its velocity × (t − t_prev); it is
// linked to a current group when at least min_overlap of the points of either one lie within
// link_distance_m of some point of the other (so a part that splits off still overlaps its
// parent, and a parent that merges into a larger group still overlaps it). Flow vectors are
// resampled every frame, so "overlap" is by distance, never by point identity. When a group has
// no points, the link is by centroid distance ≤ centroid_gate_m instead.
// The linked groups form components of a bipartite graph; per component (P previous, C current):
//   P = 0, C = 1: birth (new id);                P = 1, C = 0: death;
//   P = 1, C = 1: the id carries on;
//   P = 1, C ≥ 2: split — the largest part (most points, then lowest index) keeps the id;
//   P ≥ 2, C = 1: merge — the group keeps the id of the largest previous group;
//   P ≥ 2, C ≥ 2: regroup — the largest current group keeps the id of the largest previous one.
// Events list from_ids (previous ids, ascending) and to_ids (current ids, in current-group order).
// Splits and merges leave the tracker as perception::GroupChange (AsGroupChange), the type the
// method reports and scoring compares; births, deaths and regroups stay the tracker's own.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "perception/group_change.h"

namespace crowdbench::perception::crowd_flow {

struct GroupObservation {
  Eigen::Vector2d centroid_m{0, 0};
  Eigen::Vector2d velocity_mps{0, 0};
  std::vector<Eigen::Vector2d> points_m;
};

enum class GroupEventType { kBirth, kDeath, kSplit, kMerge, kRegroup };

const char* ToString(GroupEventType type);

struct GroupEvent {
  GroupEventType type = GroupEventType::kBirth;
  double t_s = 0;
  std::vector<int> from_ids;  ///< Track ids of the previous frame.
  std::vector<int> to_ids;    ///< Track ids of the current frame.
};

/// A split or merge as the shared group-change type; nullopt for births, deaths and regroups.
std::optional<perception::GroupChange> AsGroupChange(const GroupEvent& event);

struct GroupTrackerConfig {
  double link_distance_m = 0.3;  ///< Point-to-point distance that counts as overlap.
  double min_overlap = 0.5;      ///< Fraction of either group's points that must overlap.
  double centroid_gate_m = 1.0;  ///< Link distance of centroids for groups without points.

  /// @throws crowdbench::Error naming the field when a value is out of range.
  void Validate() const;
};

struct GroupTrackerUpdate {
  std::vector<int> ids;            ///< Per current group.
  std::vector<GroupEvent> events;  ///< Of this frame.
};

class GroupTracker {
 public:
  explicit GroupTracker(const GroupTrackerConfig& config = {});

  /// @pre t_s greater than the previous call's. @throws crowdbench::Error otherwise.
  GroupTrackerUpdate Update(double t_s, const std::vector<GroupObservation>& groups);

  const std::vector<GroupEvent>& history() const { return history_; }  ///< All events so far.

 private:
  GroupTrackerConfig config_;
  std::optional<double> t_prev_s_;
  std::vector<GroupObservation> prev_;
  std::vector<int> prev_ids_;
  int next_id_ = 0;
  std::vector<GroupEvent> history_;
};

}  // namespace crowdbench::perception::crowd_flow

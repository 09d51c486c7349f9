#pragma once
// A split or merge of groups: the one type for it from a method's output to scoring.
//
// A group method reports the changes of its tracked groups (ids: its track ids, Group::id).
// Scoring converts the motion model's events (crowds::GroupEvent, whose join counts as a merge:
// a person taken into a group) to the same type where it compares the two, so perception never
// sees ground truth and both sides are scored by kind and time alone.

#include <vector>

namespace crowdbench::perception {

enum class GroupChangeType { kSplit, kMerge };

struct GroupChange {
  GroupChangeType type = GroupChangeType::kSplit;
  double t_s = 0;             ///< When the new configuration is first seen (s).
  std::vector<int> from_ids;  ///< The groups before (a method: its track ids).
  std::vector<int> to_ids;    ///< The groups after.
};

}  // namespace crowdbench::perception

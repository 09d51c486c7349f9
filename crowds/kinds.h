#pragma once
// What distinguishes the agent kinds for the crowd: the seed 001 class each one is scored as,
// its stature and speed distributions and its footprint on the floor. Every figure cites its
// source in kinds.cc. Body shapes and gaits: crowds/body.h.
//
// Footprint: a union of discs on the agent's heading axis (body frame: x forward, y left,
// origin = footprint centre). Discs keep the contact and overlap geometry exact and cheap
// while following elongated shapes (a wheelchair is 1.05 m long and 0.65 m wide).

#include <string_view>
#include <vector>

#include "crowds/agent.h"

namespace crowdbench::crowds {

struct FootprintDisc {
  double forward_m = 0.0;  ///< Centre along the heading, from the footprint centre.
  double radius_m = 0.2;
};

struct KindProfile {
  AgentKind kind;
  std::string_view seed_class;  ///< Seed 001 class: person, wheelchair, push_wheelchair, …
  int persons;                  ///< People in the agent (push_wheelchair: 2).
  double height_mean_m, height_sd_m, height_min_m, height_max_m;  ///< Stature (standing).
  double speed_mean_mps, speed_sd_mps, speed_min_mps, speed_max_mps;  ///< Free walking speed.
  double turn_rate_radps;  ///< Largest heading rate (a wheelchair turns slower than a walker).
  bool walks;              ///< False: stands where it is placed (the standing kind).
};

const KindProfile& Profile(AgentKind kind);

/// Footprint discs of an agent of stature height_m (the size of the person scales them;
/// aids keep their size).
std::vector<FootprintDisc> Footprint(AgentKind kind, double height_m);

/// Radius of the smallest circle about the footprint centre holding the whole footprint (m).
double FootprintBoundRadius(AgentKind kind, double height_m);

}  // namespace crowdbench::crowds

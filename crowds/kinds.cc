#include "crowds/kinds.h"

#include <algorithm>
#include <array>

#include "common/error.h"

namespace crowdbench::crowds {
namespace {

// Sources of the figures:
//  [W]  Weidmann (1993), Transporttechnik der Fussgänger: free walking speed 1.34 ± 0.26 m/s.
//  [T]  Tilley, The Measure of Man and Woman (2002): adult stature ≈ 1.72 ± 0.09 m (sexes
//       pooled), shoulder breadth ≈ 0.26 × stature (0.46 m at 1.75 m).
//  [C]  CDC growth charts (2000): stature at ages 5–12 spans ≈ 1.05–1.55 m.
//  [D]  The bench's design facts (approximate figures for level indoor floors): children
//       slower than adults; manual wheelchair ≈ 1.0 m/s; walking frame / rollator
//       ≈ 0.6–0.8 m/s; crutches ≈ 0.8 m/s. The spreads are assumptions of this table.
//  [ISO] ISO 7193 (wheelchair dimensions): manual wheelchair ≤ 0.70 m wide, ≤ 1.20 m long;
//       a typical chair is 0.65 × 1.05 m, seat ≈ 0.5 m high.
//  [R]  Walking frame ≈ 0.60 m wide × 0.50 m deep × 0.85 m high [D].
constexpr std::array<KindProfile, kAgentKindCount> kProfiles = {{
    // kind                    class              persons  stature [T]/[C]       speed [W]/[D]        turn  walks
    {AgentKind::kPerson,       "person",          1, 1.72, 0.09, 1.50, 2.00, 1.34, 0.26, 0.5, 2.0, 3.0, true},
    {AgentKind::kChild,        "person",          1, 1.30, 0.12, 1.00, 1.55, 1.20, 0.20, 0.6, 1.8, 3.5, true},
    {AgentKind::kStanding,     "person",          1, 1.72, 0.09, 1.50, 2.00, 0.00, 0.00, 0.0, 0.0, 1.0, false},
    {AgentKind::kWheelchair,   "wheelchair",      1, 1.72, 0.09, 1.50, 2.00, 1.00, 0.15, 0.6, 1.5, 1.5, true},
    {AgentKind::kPushWheelchair, "push_wheelchair", 2, 1.72, 0.09, 1.50, 2.00, 1.00, 0.15, 0.6, 1.4, 1.2, true},
    {AgentKind::kCrutches,     "crutches",        1, 1.72, 0.09, 1.50, 2.00, 0.80, 0.15, 0.4, 1.2, 2.0, true},
    {AgentKind::kWalkingFrame, "walking_frame",   1, 1.68, 0.09, 1.50, 1.95, 0.70, 0.10, 0.4, 1.0, 1.5, true},
}};

constexpr double kReferenceHeight_m = 1.75;

}  // namespace

const KindProfile& Profile(AgentKind kind) {
  const int k = static_cast<int>(kind);
  CB_CHECK(k >= 0 && k < kAgentKindCount, "unknown agent kind " << k);
  return kProfiles[k];
}

std::vector<FootprintDisc> Footprint(AgentKind kind, double height_m) {
  // A walker's footprint is its shoulder breadth [T]: radius 0.23 m at 1.75 m.
  const double person_r = 0.23 * height_m / kReferenceHeight_m;
  switch (kind) {
    case AgentKind::kPerson:
    case AgentKind::kChild:
    case AgentKind::kStanding:
      return {{0.0, person_r}};
    case AgentKind::kWheelchair:
      // 0.65 × 1.05 m [ISO]: two discs of r 0.33 m 0.39 m apart (1.05 m long, 0.66 m wide);
      // the footprint centre is the chair's mid-point.
      return {{0.195, 0.33}, {-0.195, 0.33}};
    case AgentKind::kPushWheelchair:
      // The chair in front (centre 0.30 m ahead), its pusher 0.50 m behind the chair's back
      // (arms reaching the handles): 1.63 m overall.
      return {{0.495, 0.33}, {0.105, 0.33}, {-0.58, person_r}};
    case AgentKind::kCrutches:
      // Crutch tips planted ≈ 0.30 m to each side and ahead of the feet.
      return {{0.0, std::max(person_r, 0.30)}, {0.22, 0.24}};
    case AgentKind::kWalkingFrame:
      // The walker 0.22 m behind the centre, the frame (0.60 × 0.50 m [R]) ahead of it.
      return {{-0.22, person_r}, {0.26, 0.30}};
  }
  return {{0.0, person_r}};
}

double FootprintBoundRadius(AgentKind kind, double height_m) {
  double r = 0.0;
  for (const FootprintDisc& d : Footprint(kind, height_m))
    r = std::max(r, std::abs(d.forward_m) + d.radius_m);
  return r;
}

}  // namespace crowdbench::crowds

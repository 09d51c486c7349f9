#include "crowds/agent.h"

#include <array>
#include <numeric>

#include "crowds/kinds.h"

namespace crowdbench::crowds {

std::string_view KindName(AgentKind kind) {
  const int k = static_cast<int>(kind);
  return k >= 0 && k < kAgentKindCount ? kKindNames[k].first : "unknown";
}

void VisitKindWeights(config::Archive& a, const config::Key& k,
                      std::array<double, kAgentKindCount>* weights, bool allow_standing) {
  // A map given in the file replaces the defaults whole: the kinds it leaves out weigh 0.
  if (a.Reading() && a.Given(k.name)) weights->fill(0.0);
  a.VisitSection(k, [&](config::Archive& s) {
    for (int i = 0; i < kAgentKindCount; ++i) {
      if (kKindNames[i].second == AgentKind::kStanding && !allow_standing) continue;
      s.Visit({kKindNames[i].first, "relative weight of the kind"}, &(*weights)[i],
              config::Closed(0, 1e6));
    }
    s.Check(std::accumulate(weights->begin(), weights->end(), 0.0) > 0, "",
            "needs at least one kind with a positive weight");
  });
}

void AppearanceOverride::ApplyTo(Appearance* look) const {
  if (shirt_rgb) look->shirt_rgb = *shirt_rgb;
  if (trousers_rgb) look->trousers_rgb = *trousers_rgb;
  if (skin_rgb) look->skin_rgb = *skin_rgb;
  if (hair_rgb) look->hair_rgb = *hair_rgb;
  if (pattern) look->pattern = *pattern;
}

void AppearanceOverride::Serialize(config::Archive& a) {
  const std::string_view drawn = "drawn from the seed";
  config::VisitOptional(a, {"shirt_rgb", "shirt colour, linear RGB", drawn}, &shirt_rgb);
  config::VisitOptional(a, {"trousers_rgb", "trousers colour", drawn}, &trousers_rgb);
  config::VisitOptional(a, {"skin_rgb", "skin colour", drawn}, &skin_rgb);
  config::VisitOptional(a, {"hair_rgb", "hair colour", drawn}, &hair_rgb);
  const bool present = a.Reading() ? a.Given("pattern") : pattern.has_value();
  if (present || !a.Checking()) {
    int p = pattern.value_or(0);
    config::VisitEnum<int>(a, {"pattern", "clothing pattern", drawn}, &p, kPatternNames);
    if (present) pattern = p;
  }
}

void AgentSpec::Serialize(config::Archive& a) {
  a.Visit({"id", "unique id (the ground truth's)", "position in the list + 1"}, &id,
          config::IntRange{0, kMaxAgentId});
  config::VisitEnum<AgentKind>(a, {"kind", "agent kind (docs/kinds.md)"}, &kind, kKindNames);
  config::VisitEnum<Motion>(a, {"motion", "exact polyline, or the social force model walking it as a route"},
                            &motion, kMotionNames);
  a.Require("path_m", "path_m is required (a list of [x, y] points, one to stand still)");
  a.VisitPoints({"path_m", "polyline walked on the floor; one point: standing", "required"}, &path_m,
                config::kCoordinate);
  a.Check(!path_m.empty(), "path_m", "needs at least one [x, y] point");
  for (size_t j = 1; j < path_m.size(); ++j) {
    a.Check((path_m[j] - path_m[j - 1]).norm() > kSamePoint_m, "path_m[" + std::to_string(j) + "]",
            "[" + config::Num(path_m[j].x()) + ", " + config::Num(path_m[j].y()) +
                "] repeats the point before it (consecutive points must differ)");
  }
  a.Visit({"speed_mps", "walking speed, whatever the kind (Weidmann 1993: 1.34 +- 0.26)"}, &speed_mps,
          config::Closed(0, 3));
  a.Visit({"start_time_s", "waits at the first point until then"}, &start_time_s,
          config::Closed(0, 3600));
  config::VisitEnum<PathEnd>(a, {"end", "at the end of the path (leave: social force only)"}, &end,
                             kPathEndNames);
  a.Check(!(end == PathEnd::kLeave && motion != Motion::kSocialForce), "end",
          "leave needs motion: social_force (a scripted agent cannot leave the scene)");
  if (end == PathEnd::kLoop && path_m.size() > 1 &&
      (path_m.back() - path_m.front()).norm() <= kSamePoint_m) {
    a.Check(false, "path_m[" + std::to_string(path_m.size() - 1) + "]",
            "[" + config::Num(path_m.back().x()) + ", " + config::Num(path_m.back().y()) +
                "] is the first point again: a loop closes itself, leave the last point out");
  }
  // Stature defaults to the kind's mean (a child is not 1.75 m tall).
  if (a.Reading() && !a.Given("height_m")) height_m = Profile(kind).height_mean_m;
  a.Visit({"height_m", "stature; the body scales with it (push_wheelchair: the pusher)", "the kind's mean"}, &height_m,
          config::Closed(0.8, 2.3));
  a.Visit({"second_height_m", "push_wheelchair: stature of the seated person"}, &second_height_m,
          config::Closed(0.8, 2.3));
  a.Check(!(a.Given("second_height_m") && kind != AgentKind::kPushWheelchair), "second_height_m",
          "applies to kind push_wheelchair only (the seated person)");
  config::VisitStruct(a, {"appearance", "colours fixed by the scenario"}, &appearance_given);
  config::VisitEnum<Pose>(a, {"pose", "what the person does with their body (docs/poses.md)"}, &pose,
                          kPoseNames);
  const bool walker_kind = kind == AgentKind::kPerson || kind == AgentKind::kChild || kind == AgentKind::kStanding;
  a.Check(pose == Pose::kUpright || walker_kind, "pose",
          std::string(PoseName(pose)) + " applies to kinds person, child and standing, not " +
              std::string(KindName(kind)));
  a.Check(!(PoseStaysPut(pose) && path_m.size() > 1), "pose",
          std::string(PoseName(pose)) + " keeps the person in place: give path_m one point");
  a.Check(!(PoseStaysPut(pose) && motion != Motion::kScripted), "pose",
          std::string(PoseName(pose)) + " needs motion: scripted (the person stays put)");
  a.Visit({"facing_deg", "one-point path: the direction faced, from +x towards +y"}, &facing_deg,
          config::Closed(-360, 360));
  a.Check(!(a.Given("facing_deg") && path_m.size() > 1), "facing_deg",
          "applies to a one-point path only (a walker faces along its path)");
}

std::string_view PoseName(Pose pose) {
  const int k = static_cast<int>(pose);
  return k >= 0 && k < kPoseCount ? kPoseNames[k].first : "unknown";
}

bool PoseStaysPut(Pose pose) {
  return pose == Pose::kBending || pose == Pose::kLeaning || pose == Pose::kSitting ||
         pose == Pose::kCrouching;
}

std::string_view PathEndName(PathEnd end) {
  switch (end) {
    case PathEnd::kStop:
      return "stop";
    case PathEnd::kLoop:
      return "loop";
    case PathEnd::kBounce:
      return "bounce";
    case PathEnd::kLeave:
      return "leave";
  }
  return "unknown";
}

std::string_view MotionName(Motion motion) {
  switch (motion) {
    case Motion::kScripted:
      return "scripted";
    case Motion::kSocialForce:
      return "social_force";
    case Motion::kPool:
      return "pool";
  }
  return "unknown";
}

}  // namespace crowdbench::crowds

#include "crowds/agent.h"

#include <array>

namespace crowdbench::crowds {
namespace {

constexpr std::array<std::string_view, kAgentKindCount> kKindNames = {
    "person", "child", "standing", "wheelchair", "push_wheelchair", "crutches", "walking_frame"};

}  // namespace

std::string_view KindName(AgentKind kind) {
  const int k = static_cast<int>(kind);
  return k >= 0 && k < kAgentKindCount ? kKindNames[k] : "unknown";
}

std::optional<AgentKind> KindFromName(std::string_view name) {
  for (int k = 0; k < kAgentKindCount; ++k)
    if (kKindNames[k] == name) return static_cast<AgentKind>(k);
  return std::nullopt;
}

std::string AllKindNames() {
  std::string s;
  for (std::string_view n : kKindNames) {
    if (!s.empty()) s += ", ";
    s += n;
  }
  return s;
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

std::optional<PathEnd> PathEndFromName(std::string_view name) {
  if (name == "stop") return PathEnd::kStop;
  if (name == "loop") return PathEnd::kLoop;
  if (name == "bounce") return PathEnd::kBounce;
  if (name == "leave") return PathEnd::kLeave;
  return std::nullopt;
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

std::optional<Motion> MotionFromName(std::string_view name) {
  if (name == "scripted") return Motion::kScripted;
  if (name == "social_force") return Motion::kSocialForce;
  return std::nullopt;  // pooled bodies come from flows, never from the file
}

}  // namespace crowdbench::crowds

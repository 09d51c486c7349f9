#include "crowds/agent.h"

namespace crowdbench::crowds {

std::string_view KindName(AgentKind kind) {
  switch (kind) {
    case AgentKind::kPerson:
      return "person";
  }
  return "unknown";
}

std::optional<AgentKind> KindFromName(std::string_view name) {
  if (name == "person") return AgentKind::kPerson;
  return std::nullopt;
}

std::string AllKindNames() { return "person"; }

std::string_view PathEndName(PathEnd end) {
  switch (end) {
    case PathEnd::kStop:
      return "stop";
    case PathEnd::kLoop:
      return "loop";
    case PathEnd::kBounce:
      return "bounce";
  }
  return "unknown";
}

std::optional<PathEnd> PathEndFromName(std::string_view name) {
  if (name == "stop") return PathEnd::kStop;
  if (name == "loop") return PathEnd::kLoop;
  if (name == "bounce") return PathEnd::kBounce;
  return std::nullopt;
}

}  // namespace crowdbench::crowds

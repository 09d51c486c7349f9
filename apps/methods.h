#pragma once
// The perception methods the bench carries, registered once: each method's folder describes it
// (name, summary, capabilities, config, factory); this is the one list of them.

#include "perception/registry.h"

namespace crowdbench::apps {

const perception::MethodRegistry& BuiltInMethods();

/// Every registered method's default parameters, by name.
perception::MethodConfigs DefaultMethodConfigs();

}  // namespace crowdbench::apps

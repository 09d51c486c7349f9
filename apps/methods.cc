#include "apps/methods.h"

#include "perception/crowd_flow/flow_method.h"
#include "perception/euclidean_clusters/euclidean_clusters.h"
#include "perception/head_detector/head_detector.h"
#include "perception/hog/hog_people.h"
#include "perception/mobility_aids/mobility_aids_method.h"
#include "perception/pcl_people/pcl_people.h"

namespace crowdbench::apps {

const perception::MethodRegistry& BuiltInMethods() {
  static const perception::MethodRegistry registry = [] {
    perception::MethodRegistry r;
    r.Add(perception::euclidean_clusters::Info());  // first: the default method
    r.Add(perception::crowd_flow::Info());
    r.Add(perception::hog::Info());
    r.Add(perception::mobility_aids::Info());
    r.Add(perception::head_detector::Info());
    r.Add(perception::pcl_people::Info());
    return r;
  }();
  return registry;
}

perception::MethodConfigs DefaultMethodConfigs() {
  perception::MethodConfigs configs;
  for (const perception::MethodInfo& m : BuiltInMethods().methods()) {
    configs.Set(m.name, m.default_config());
  }
  return configs;
}

}  // namespace crowdbench::apps

#include "perception/registry.h"

#include "common/error.h"

namespace crowdbench::perception {

void MethodRegistry::Add(MethodInfo info) {
  CB_CHECK(Find(info.name) == nullptr, "perception method " << info.name << " is registered twice");
  methods_.push_back(std::move(info));
}

const MethodInfo* MethodRegistry::Find(const std::string& name) const {
  for (const MethodInfo& m : methods_) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

void MethodConfigs::Set(const std::string& name, std::unique_ptr<MethodConfig> config) {
  for (auto& [have, c] : items_) {
    if (have == name) {
      c = std::move(config);
      return;
    }
  }
  items_.emplace_back(name, std::move(config));
}

const MethodConfig& MethodConfigs::At(const std::string& name) const {
  for (const auto& [have, c] : items_) {
    if (have == name) return *c;
  }
  CB_FAIL("no parameters of a perception method called " << name);
}

MethodConfig& MethodConfigs::At(const std::string& name) {
  return const_cast<MethodConfig&>(static_cast<const MethodConfigs&>(*this).At(name));
}

std::vector<std::string> MethodRegistry::Names() const {
  std::vector<std::string> names;
  for (const MethodInfo& m : methods_) names.push_back(m.name);
  return names;
}

}  // namespace crowdbench::perception

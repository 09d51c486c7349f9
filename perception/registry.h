#pragma once
// The registry of perception methods: each method's folder describes it once — its name in a
// scenario, a one-line summary, what it can do (Capabilities), its config (keys declared by the
// config's Serialize) and how to make it — so that no code outside the method names it by a
// string. The bench's methods are registered in one place (apps/methods.cc); a plugin adds its
// own the same way.

#include <functional>
#include <memory>
#include <string_view>
#include <utility>
#include <string>
#include <vector>

#include "common/config.h"
#include "common/error.h"
#include "perception/method.h"

namespace crowdbench::perception {

/// What a method does, for the runner and the scoring.
struct Capabilities {
  bool reports_groups = false;        ///< Groups of people (scored by the crowd measures).
  bool needs_previous_frame = false;  ///< Works on pairs of frames (the first gives nothing).
  bool image_boxes = false;           ///< Detections carry image boxes (scored by box IoU too).
  /// Detections carry head centres (Detection::head_W), scored by seed 002's head rule too
  /// (scoring/head_score.h): precision/recall over the score, EER, AP.
  bool head_estimates = false;
};

/// A method's parameters, whatever their type: the keys its Serialize declares.
class MethodConfig {
 public:
  virtual ~MethodConfig() = default;
  virtual void Serialize(config::Archive& a) = 0;
  virtual std::unique_ptr<MethodConfig> Clone() const = 0;
};

/// The MethodConfig of a config struct C (with Serialize(config::Archive&)).
template <typename C>
class MethodConfigOf final : public MethodConfig {
 public:
  explicit MethodConfigOf(C value = {}) : value(std::move(value)) {}
  void Serialize(config::Archive& a) override { value.Serialize(a); }
  std::unique_ptr<MethodConfig> Clone() const override {
    return std::make_unique<MethodConfigOf<C>>(value);
  }
  C value;
};

/// The C inside `config`. @throws Error when it holds another type.
template <typename C>
const C& ConfigAs(const MethodConfig& config);
template <typename C>
C& ConfigAs(MethodConfig& config);

struct MethodInfo {
  std::string name;     ///< In a scenario's perception.methods and as its section's key.
  std::string summary;  ///< One line, for the schema and --help.
  Capabilities capabilities;
  std::function<std::unique_ptr<MethodConfig>()> default_config;
  /// @throws Error (ConfigError naming the key) when the config breaks its declared rules.
  std::function<std::unique_ptr<Method>(const MethodConfig&)> make;
};

/// A MethodInfo for a method M constructed from a config C.
template <typename M, typename C>
MethodInfo Describe(std::string name, std::string summary, Capabilities capabilities) {
  MethodInfo info;
  info.name = std::move(name);
  info.summary = std::move(summary);
  info.capabilities = capabilities;
  info.default_config = [] { return std::make_unique<MethodConfigOf<C>>(); };
  info.make = [](const MethodConfig& c) -> std::unique_ptr<Method> {
    return std::make_unique<M>(ConfigAs<C>(c));
  };
  return info;
}

/// Each method's parameters by its name, copied whole when copied.
class MethodConfigs {
 public:
  MethodConfigs() = default;
  MethodConfigs(const MethodConfigs& other) { *this = other; }
  MethodConfigs& operator=(const MethodConfigs& other) {
    if (this == &other) return *this;
    items_.clear();
    for (const auto& [name, config] : other.items_) items_.emplace_back(name, config->Clone());
    return *this;
  }
  MethodConfigs(MethodConfigs&&) = default;
  MethodConfigs& operator=(MethodConfigs&&) = default;

  void Set(const std::string& name, std::unique_ptr<MethodConfig> config);
  /// @throws Error when no method of that name has parameters here.
  MethodConfig& At(const std::string& name);
  const MethodConfig& At(const std::string& name) const;
  /// The parameters of method `name`, of type C.
  template <typename C>
  C& Get(std::string_view name) {
    return ConfigAs<C>(At(std::string(name)));
  }
  template <typename C>
  const C& Get(std::string_view name) const {
    return ConfigAs<C>(At(std::string(name)));
  }

 private:
  std::vector<std::pair<std::string, std::unique_ptr<MethodConfig>>> items_;
};

class MethodRegistry {
 public:
  /// @throws Error when a method of that name is registered already.
  void Add(MethodInfo info);
  /// Null when no method has that name.
  const MethodInfo* Find(const std::string& name) const;
  const std::vector<MethodInfo>& methods() const { return methods_; }
  std::vector<std::string> Names() const;

 private:
  std::vector<MethodInfo> methods_;
};

template <typename C>
const C& ConfigAs(const MethodConfig& config) {
  const auto* typed = dynamic_cast<const MethodConfigOf<C>*>(&config);
  if (typed == nullptr) internal::ThrowError("a method was given a config of another type");
  return typed->value;
}

template <typename C>
C& ConfigAs(MethodConfig& config) {
  return const_cast<C&>(ConfigAs<C>(static_cast<const MethodConfig&>(config)));
}

}  // namespace crowdbench::perception

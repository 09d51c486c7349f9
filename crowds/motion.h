#pragma once
// Motion models move the agents. Input: the agent specs (fixed). Output: every agent's state at
// the current time. The model advances in time steps; states are exact (analytic velocities).
//
// ScriptedPaths walks each agent along its polyline at its own constant speed — the exact paths
// that edge-case scenarios need. The social-force crowd plugs in behind the same interface.

#include <memory>
#include <vector>

#include "crowds/agent.h"

namespace crowdbench::crowds {

class MotionModel {
 public:
  virtual ~MotionModel() = default;
  /// Moves every agent forward by dt_s (> 0).
  virtual void Advance(double dt_s) = 0;
  virtual double time_s() const = 0;
  /// States in the order of the specs given at construction.
  virtual const std::vector<AgentState>& states() const = 0;
};

class ScriptedPaths final : public MotionModel {
 public:
  /// @throws Error on an empty path, a non-positive speed or duplicate points.
  explicit ScriptedPaths(std::vector<AgentSpec> specs);
  void Advance(double dt_s) override;
  double time_s() const override { return time_s_; }
  const std::vector<AgentState>& states() const override { return states_; }

  /// Arc length the agent has walked by time t (m), before folding onto the path.
  static double WalkedDistance(const AgentSpec& spec, double path_length_m, double t_s);

 private:
  void Evaluate();
  std::vector<AgentSpec> specs_;
  std::vector<std::vector<double>> cumulative_m_;  // per agent: arc length at each vertex
  std::vector<AgentState> states_;
  double time_s_ = 0.0;
};

}  // namespace crowdbench::crowds

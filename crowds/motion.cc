#include "crowds/motion.h"

#include <cmath>

#include "common/error.h"
#include "crowds/body.h"

namespace crowdbench::crowds {
namespace {

// Vertices of the path actually walked: a loop returns to its start.
std::vector<Eigen::Vector2d> WalkedVertices(const AgentSpec& s) {
  std::vector<Eigen::Vector2d> v = s.path_m;
  if (s.end == PathEnd::kLoop && v.size() > 1) v.push_back(v.front());
  return v;
}

}  // namespace

ScriptedPaths::ScriptedPaths(std::vector<AgentSpec> specs) : specs_(std::move(specs)) {
  for (const AgentSpec& s : specs_) {
    CB_CHECK(!s.path_m.empty(), "agent " << s.id << ": path_m needs at least one point");
    CB_CHECK(s.speed_mps >= 0.0, "agent " << s.id << ": speed_mps must be >= 0");
    const auto v = WalkedVertices(s);
    std::vector<double> cum{0.0};
    for (size_t i = 1; i < v.size(); ++i) {
      const double len = (v[i] - v[i - 1]).norm();
      CB_CHECK(len > 1e-6, "agent " << s.id << ": path_m points " << i - 1 << " and "
                                    << (i == s.path_m.size() ? 0 : i)
                                    << " coincide");
      cum.push_back(cum.back() + len);
    }
    cumulative_m_.push_back(std::move(cum));
  }
  states_.resize(specs_.size());
  Evaluate();
}

void ScriptedPaths::Advance(double dt_s) {
  CB_CHECK(dt_s > 0.0, "ScriptedPaths::Advance: dt_s must be > 0");
  time_s_ += dt_s;
  Evaluate();
}

double ScriptedPaths::WalkedDistance(const AgentSpec& spec, double path_length_m, double t_s) {
  const double walking_s = std::max(0.0, t_s - spec.start_time_s);
  double s = spec.speed_mps * walking_s;
  if (spec.end == PathEnd::kStop || path_length_m <= 0.0) s = std::min(s, path_length_m);
  return s;
}

void ScriptedPaths::Evaluate() {
  for (size_t a = 0; a < specs_.size(); ++a) {
    const AgentSpec& spec = specs_[a];
    const auto v = WalkedVertices(spec);
    const std::vector<double>& cum = cumulative_m_[a];
    const double length = cum.back();
    const double walked = WalkedDistance(spec, length, time_s_);
    // Fold the walked distance onto the path.
    double s = walked;
    int direction = 1;
    if (length > 0.0) {
      if (spec.end == PathEnd::kLoop) {
        s = std::fmod(walked, length);
      } else if (spec.end == PathEnd::kBounce) {
        const double period = std::fmod(walked, 2.0 * length);
        s = period <= length ? period : 2.0 * length - period;
        direction = period <= length ? 1 : -1;
      }
    }
    AgentState& st = states_[a];
    st.id = spec.id;
    st.kind = spec.kind;
    st.odometer_m = walked;
    if (v.size() == 1) {
      st.p_W = v[0];
      st.heading_rad = std::remainder(spec.facing_deg * M_PI / 180.0, 2.0 * M_PI);
      st.v_W.setZero();
      st.speed_mps = 0.0;
      st.gait_phase_rad = 0.0;
      continue;
    }
    size_t seg = 0;
    while (seg + 2 < v.size() && cum[seg + 1] < s) ++seg;
    const Eigen::Vector2d dir = (v[seg + 1] - v[seg]) / (cum[seg + 1] - cum[seg]);
    st.p_W = v[seg] + dir * (s - cum[seg]);
    const bool moving = time_s_ >= spec.start_time_s && spec.speed_mps > 0.0 &&
                        !(spec.end == PathEnd::kStop && walked >= length);
    const Eigen::Vector2d facing = dir * direction;
    st.heading_rad = std::atan2(facing.y(), facing.x());
    st.speed_mps = moving ? spec.speed_mps : 0.0;
    st.v_W = facing * st.speed_mps;
    st.gait_phase_rad = 2.0 * M_PI * std::fmod(walked / GaitCycleLength(spec), 1.0);
  }
}

}  // namespace crowdbench::crowds

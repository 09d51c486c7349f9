#pragma once
#include <chrono>

namespace crowdbench {

/// Wall-clock milliseconds since construction or the last Lap().
class Stopwatch {
 public:
  Stopwatch() : start_(Clock::now()) {}
  double ElapsedMs() const {
    return std::chrono::duration<double, std::milli>(Clock::now() - start_).count();
  }
  double Lap() {
    const auto now = Clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - start_).count();
    start_ = now;
    return ms;
  }

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point start_;
};

}  // namespace crowdbench

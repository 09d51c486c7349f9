#pragma once
// The perception seam. A method turns the current sensor frame (and the previous one, for
// methods that need motion) into detections and groups. It never sees ground truth: the
// SensorFrame holds only what a real sensor and the robot's calibration give.

#include <memory>
#include <string>
#include <vector>

#include "perception/output.h"
#include "render/sensor_frame.h"

namespace crowdbench::perception {

class Method {
 public:
  virtual ~Method() = default;
  virtual std::string name() const = 0;
  /// @param previous the frame before `current`, or null on the first frame.
  virtual PerceptionOutput Process(const render::SensorFrame& current,
                                   const render::SensorFrame* previous) = 0;
};

}  // namespace crowdbench::perception

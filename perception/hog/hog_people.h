#pragma once
// The baseline of seed 000's Fig. 6: OpenCV's HOG people detector (Dalal & Triggs 2005, the
// built-in 64 × 128 SVM) on the colour image. Each box becomes a detection on the floor at the
// median valid depth of its central third (the floor point below its feet when the box has no
// depth); the box, shrunk to the person inside the window, is kept for box matching.

#include <opencv2/objdetect.hpp>

#include "common/config.h"
#include "perception/method.h"
#include "perception/registry.h"

namespace crowdbench::perception::hog {

struct HogPeopleConfig {
  double hit_threshold = 0.0;   ///< SVM margin (OpenCV's default).
  int window_stride_px = 8;
  double scale = 1.05;          ///< Pyramid step.
  double group_threshold = 2;   ///< Overlapping windows merged into one box.

  void Serialize(config::Archive& a) {
    a.Visit({"hit_threshold", "SVM margin a window must pass"}, &hit_threshold,
            config::Closed(-10, 10));
    a.Visit({"window_stride_px", "step of the detection window"}, &window_stride_px,
            config::IntRange{1, 64});
    a.Visit({"scale", "step of the image pyramid"}, &scale, config::Open(1, 4));
    a.Visit({"group_threshold", "overlapping windows that make one box"}, &group_threshold,
            config::Closed(0, 100));
  }
};

/// The method's entry in the registry: "hog".
MethodInfo Info();

class HogPeople : public Method {
 public:
  explicit HogPeople(const HogPeopleConfig& config);
  std::string name() const override;
  PerceptionOutput Process(const render::SensorFrame& current,
                           const render::SensorFrame* previous) override;

 private:
  HogPeopleConfig config_;
  cv::HOGDescriptor hog_;
};

}  // namespace crowdbench::perception::hog

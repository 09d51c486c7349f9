#pragma once
// The baseline of seed 000's Fig. 6: OpenCV's HOG people detector (Dalal & Triggs 2005, the
// built-in 64 × 128 SVM) on the colour image. Each box becomes a detection on the floor at the
// median valid depth of its central third (the floor point below its feet when the box has no
// depth); the box, shrunk to the person inside the window, is kept for box matching.

#include <opencv2/objdetect.hpp>

#include "perception/method.h"

namespace crowdbench::perception::hog {

struct HogPeopleConfig {
  double hit_threshold = 0.0;   ///< SVM margin (OpenCV's default).
  int window_stride_px = 8;
  double scale = 1.05;          ///< Pyramid step.
  double group_threshold = 2;   ///< Overlapping windows merged into one box.
};

class HogPeople : public Method {
 public:
  explicit HogPeople(const HogPeopleConfig& config);
  std::string name() const override { return "hog"; }
  PerceptionOutput Process(const render::SensorFrame& current,
                           const render::SensorFrame* previous) override;

 private:
  HogPeopleConfig config_;
  cv::HOGDescriptor hog_;
};

}  // namespace crowdbench::perception::hog

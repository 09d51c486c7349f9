#include "perception/hog/hog_people.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "common/stats.h"
#include "common/stopwatch.h"

namespace crowdbench::perception::hog {

HogPeople::HogPeople(const HogPeopleConfig& config) : config_(config) {
  hog_.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector());
}

PerceptionOutput HogPeople::Process(const render::SensorFrame& current, const render::SensorFrame*) {
  PerceptionOutput out;
  Stopwatch sw;
  std::vector<cv::Rect> boxes;
  std::vector<double> weights;
  const cv::Size stride(config_.window_stride_px, config_.window_stride_px);
  hog_.detectMultiScale(current.bgr, boxes, weights, config_.hit_threshold, stride, cv::Size(0, 0),
                        config_.scale, config_.group_threshold);
  out.stage_ms["detect"] = sw.Lap();
  const cv::Rect image(0, 0, current.bgr.cols, current.bgr.rows);
  for (size_t i = 0; i < boxes.size(); ++i) {
    // The detector's window holds a margin round the person: shrunk as OpenCV's own
    // peopledetect sample does (80 % of the width and height, 10 % / 7 % in from the corner).
    cv::Rect r = boxes[i];
    r.x += cvRound(r.width * 0.1), r.width = cvRound(r.width * 0.8);
    r.y += cvRound(r.height * 0.07), r.height = cvRound(r.height * 0.8);
    const cv::Rect b = r & image;
    if (b.area() <= 0) continue;
    Detection d;
    d.box_px = Eigen::Vector4i(b.x, b.y, b.x + b.width - 1, b.y + b.height - 1);
    d.score = i < weights.size() ? std::clamp(weights[i], 0.0, 1.0) : 1.0;
    // The person's depth: the median valid depth in the central third of the box.
    const cv::Rect core(b.x + b.width / 3, b.y + b.height / 3, std::max(1, b.width / 3),
                        std::max(1, b.height / 3));
    std::vector<double> z;
    for (int r = core.y; r < core.y + core.height; ++r)
      for (int c = core.x; c < core.x + core.width; ++c) {
        const float v = current.depth_m.at<float>(r, c);
        if (v > 0) z.push_back(v);
      }
    if (!z.empty()) {
      const Eigen::Vector3d p_C =
          current.intrinsics.Unproject(b.x + 0.5 * b.width, b.y + 0.5 * b.height, Median(z));
      d.p_W = (current.X_WC * p_C).head<2>();
    } else {
      // No depth in the box: the floor point below its bottom centre (the feet), through the
      // known camera pose. A box whose feet ray misses the floor is dropped.
      const Eigen::Vector3d ray_W = current.X_WC.linear() *
          current.intrinsics.Unproject(b.x + 0.5 * b.width, b.y + b.height - 1, 1.0);
      const Eigen::Vector3d eye_W = current.X_WC.translation();
      if (ray_W.z() >= -1e-6) continue;
      d.p_W = (eye_W - eye_W.z() / ray_W.z() * ray_W).head<2>();
    }
    out.detections.push_back(d);
  }
  out.counts["boxes"] = static_cast<int>(boxes.size());
  out.stage_ms["place"] = sw.Lap();
  return out;
}

}  // namespace crowdbench::perception::hog

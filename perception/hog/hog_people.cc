#include "perception/hog/hog_people.h"

#include <algorithm>
#include <tuple>
#include <opencv2/imgproc.hpp>

#include "common/stats.h"
#include "common/stopwatch.h"

namespace crowdbench::perception::hog {

namespace {
constexpr const char* kName = "hog";

/// OpenCV collects the windows of its pyramid levels from parallel threads, so the boxes come
/// out in an order that changes from run to run: put them in the order of their image position.
void SortBoxes(std::vector<cv::Rect>* boxes, std::vector<double>* weights) {
  std::vector<size_t> order(boxes->size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto key = [&](size_t i) {
    const cv::Rect& r = (*boxes)[i];
    return std::make_tuple(r.y, r.x, r.height, r.width, i < weights->size() ? (*weights)[i] : 0.0);
  };
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return key(a) < key(b); });
  std::vector<cv::Rect> sorted_boxes;
  std::vector<double> sorted_weights;
  for (size_t i : order) {
    sorted_boxes.push_back((*boxes)[i]);
    if (i < weights->size()) sorted_weights.push_back((*weights)[i]);
  }
  *boxes = std::move(sorted_boxes);
  if (sorted_weights.size() == boxes->size()) *weights = std::move(sorted_weights);
}
}  // namespace

MethodInfo Info() {
  return Describe<HogPeople, HogPeopleConfig>(
      kName, "OpenCV's HOG people detector on the colour image (seed 000's baseline, Fig. 6)",
      {.reports_groups = true, .needs_previous_frame = false, .image_boxes = true});
}

HogPeople::HogPeople(const HogPeopleConfig& config) : config_(config) {
  config::ValidateOrThrow(config_);
  hog_.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector());
}

std::string HogPeople::name() const { return kName; }

PerceptionOutput HogPeople::Process(const render::SensorFrame& current, const render::SensorFrame*) {
  PerceptionOutput out;
  Stopwatch sw;
  std::vector<cv::Rect> boxes;
  std::vector<double> weights;
  const cv::Size stride(config_.window_stride_px, config_.window_stride_px);
  hog_.detectMultiScale(current.bgr, boxes, weights, config_.hit_threshold, stride, cv::Size(0, 0),
                        config_.scale, config_.group_threshold);
  SortBoxes(&boxes, &weights);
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
  out.health.points_used = static_cast<int>(boxes.size());
  if (out.detections.empty()) {
    out.health.why_nothing = boxes.empty() ? "no window passed the detector"
                                           : "every box left the image or had no floor under it";
  }
  return out;
}

}  // namespace crowdbench::perception::hog

#include "perception/pcl_people/hog_features.h"

#include <pcl/people/hog.h>
#include <pcl/people/person_classifier.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include "common/error.h"

namespace crowdbench::perception::pcl_people {

namespace {

using RgbImage = pcl::PointCloud<pcl::RGB>;

// The crop as PersonClassifier::copyMakeBorder makes it: `width` × `height`, black where it
// leaves the image, the rest copied from `bgr` (channels to PCL's r, g, b).
RgbImage::Ptr CutBox(const cv::Mat& bgr, const CropRect& c) {
  auto box = std::make_shared<RgbImage>();
  pcl::RGB black;
  black.r = black.g = black.b = 0;
  box->points.assign(static_cast<size_t>(c.width) * c.height, black);
  box->width = c.width;
  box->height = c.height;
  const int x_start_in = std::max(0, c.x), x_end_in = std::min(bgr.cols - 1, c.x + c.width - 1);
  const int y_start_in = std::max(0, c.y), y_end_in = std::min(bgr.rows - 1, c.y + c.height - 1);
  const int x_start_out = std::max(0, -c.x), y_start_out = std::max(0, -c.y);
  for (int i = 0; i < y_end_in - y_start_in + 1; ++i) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y_start_in + i);
    for (int j = 0; j < x_end_in - x_start_in + 1; ++j) {
      const cv::Vec3b& px = row[x_start_in + j];
      pcl::RGB& out = (*box)(x_start_out + j, y_start_out + i);
      out.r = px[2], out.g = px[1], out.b = px[0];
    }
  }
  return box;
}

void CheckImage(const cv::Mat& bgr, const char* what) {
  CB_CHECK(bgr.type() == CV_8UC3, what << " must be an 8-bit BGR image (CV_8UC3), got type "
                                        << bgr.type());
}

HogDescriptor HogOfBox(const pcl::PointCloud<pcl::RGB>::Ptr& box) {
  WarmUpPclHog();
  // PersonClassifier::evaluate from here on, with PCL's own resize and HOG.
  pcl::people::PersonClassifier<pcl::RGB> classifier;
  auto input = box;
  auto sample = std::make_shared<RgbImage>();
  classifier.resize(input, sample, kWindowWidth, kWindowHeight);
  const uint32_t h = sample->height, w = sample->width;
  const size_t delta = static_cast<size_t>(h) * w;
  std::vector<float> planes(3 * delta);
  for (uint32_t row = 0; row < h; ++row) {
    for (uint32_t col = 0; col < w; ++col) {
      const pcl::RGB& p = (*sample)(col, row);
      planes[row + h * col] = static_cast<float>(p.r) / 255;
      planes[row + h * col + delta] = static_cast<float>(p.g) / 255;
      planes[row + h * col + delta * 2] = static_cast<float>(p.b) / 255;
    }
  }
  HogDescriptor descriptor(kHogLength, 0.f);
  pcl::people::HOG().compute(planes.data(), descriptor.data());
  return descriptor;
}

}  // namespace

void WarmUpPclHog() {
  // pcl::people::HOG fills a static arc-cosine table on its first use, unguarded: fill it once
  // here, before any two threads can race on it.
  static std::once_flag once;
  std::call_once(once, [] {
    std::vector<float> image(static_cast<size_t>(3) * kWindowWidth * kWindowHeight, 0.f);
    std::vector<float> descriptor(kHogLength, 0.f);
    pcl::people::HOG().compute(image.data(), descriptor.data());
  });
}

PersonWindow WindowOfProjections(const Eigen::Vector2f& top_px, const Eigen::Vector2f& bottom_px,
                                 const Eigen::Vector2f& centre_px) {
  return {bottom_px.y() - top_px.y(), centre_px.x(), centre_px.y()};
}

PersonWindow WindowOfPerson(const Eigen::Vector3d& feet_C, const Eigen::Vector3d& head_top_C,
                            const render::Intrinsics& k) {
  // As GroundBasedPeopleDetectionApp::compute: K·p, then divided by its third coordinate.
  Eigen::Matrix3f K;
  K << static_cast<float>(k.fx), 0, static_cast<float>(k.cx), 0, static_cast<float>(k.fy),
      static_cast<float>(k.cy), 0, 0, 1;
  auto project = [&](const Eigen::Vector3f& p) {
    Eigen::Vector3f q = K * p;
    q /= q(2);
    return Eigen::Vector2f(q.x(), q.y());
  };
  const Eigen::Vector3f bottom = feet_C.cast<float>(), top = head_top_C.cast<float>();
  const Eigen::Vector3f centre = bottom + 0.5f * (top - bottom);
  return WindowOfProjections(project(top), project(bottom), project(centre));
}

PersonWindow WindowOfHeadAndFeet(const Eigen::Vector2f& head_top_px, const Eigen::Vector2f& feet_px) {
  return WindowOfProjections(head_top_px, feet_px, 0.5f * (head_top_px + feet_px));
}

PersonWindow WindowOfBox(const Eigen::Vector4i& box_px) {
  return {static_cast<float>(box_px[3] - box_px[1] + 1), 0.5f * static_cast<float>(box_px[0] + box_px[2]),
          0.5f * static_cast<float>(box_px[1] + box_px[3])};
}

CropRect CropOf(const PersonWindow& w) {
  // PersonClassifier::evaluate(float height_person, float xc, float yc, …), term by term and
  // type by type (float · int / double, int / 2 an integer division). Values no image can hold
  // (and NaN) give no crop rather than an undefined cast.
  constexpr float kLimit = 1e6f;
  if (!(std::abs(w.height_px) < kLimit && std::abs(w.xc_px) < kLimit && std::abs(w.yc_px) < kLimit))
    return {};
  const float height_person = w.height_px;
  const int window_height = kWindowHeight, window_width = kWindowWidth;
  CropRect c;
  c.height = std::floor((height_person * window_height) / (0.75 * window_height) + 0.5);
  c.width = std::floor((height_person * window_width) / (0.75 * window_height) + 0.5);
  c.x = std::floor(w.xc_px - c.width / 2 + 0.5);
  c.y = std::floor(w.yc_px - c.height / 2 + 0.5);
  return c;
}

HogDescriptor ComputeHog(const cv::Mat& bgr, const PersonWindow& window) {
  CB_CHECK(!bgr.empty(), "the image is empty");
  CheckImage(bgr, "the image");
  const CropRect c = CropOf(window);
  if (c.height <= 0 || static_cast<double>(c.width) * c.height > kMaxCropPixels) return {};
  return HogOfBox(CutBox(bgr, c));
}

HogDescriptor ComputeHogOfCrop(const cv::Mat& crop_bgr) {
  CheckImage(crop_bgr, "the crop");
  return HogOfBox(CutBox(crop_bgr, CropRect{0, 0, crop_bgr.cols, crop_bgr.rows}));
}

}  // namespace crowdbench::perception::pcl_people

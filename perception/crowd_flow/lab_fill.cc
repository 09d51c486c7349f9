#include "perception/crowd_flow/lab_fill.h"

#include <opencv2/imgproc.hpp>

#include <atomic>
#include <cmath>

#include "common/error.h"
#include "common/parallel.h"

namespace crowdbench::perception::crowd_flow {

namespace {

// OpenCV's 8-bit L*a*b*: L·255/100, a + 128, b + 128 (sRGB gamma and D65 white as the float path,
// rounded to bytes), back to CIE units.
inline cv::Vec3f FromLab8(const cv::Vec3b& v) {
  return {v[0] * (100.0f / 255.0f), v[1] - 128.0f, v[2] - 128.0f};
}

}  // namespace

cv::Mat BgrToLab(const cv::Mat& bgr) {
  CB_CHECK(bgr.type() == CV_8UC3, "lab_fill: the colour image must be CV_8UC3 (BGR)");
  cv::Mat lab8, lab;
  cv::cvtColor(bgr, lab8, cv::COLOR_BGR2Lab);
  // FromLab8 per pixel, so that FindLabNeighbour on this image and FillInvalidDepth compare the
  // very same values.
  lab.create(bgr.size(), CV_32FC3);
  for (int r = 0; r < bgr.rows; ++r) {
    const cv::Vec3b* in = lab8.ptr<cv::Vec3b>(r);
    cv::Vec3f* out = lab.ptr<cv::Vec3f>(r);
    for (int c = 0; c < bgr.cols; ++c) out[c] = FromLab8(in[c]);
  }
  return lab;
}

namespace {

// The donor search of FindLabNeighbour over any L*a*b* source: lab_at(r, c) → cv::Vec3f.
template <typename LabAt>
std::optional<LabMatch> Search(const cv::Mat& depth_m, int row, int col, int k, LabAt&& lab_at) {
  const cv::Vec3f c = lab_at(row, col);
  std::optional<LabMatch> best;
  int best_r2 = 0;
  float best_e2 = 0;
  for (int r = std::max(0, row - k); r <= std::min(depth_m.rows - 1, row + k); ++r) {
    const float* d = depth_m.ptr<float>(r);
    for (int q = std::max(0, col - k); q <= std::min(depth_m.cols - 1, col + k); ++q) {
      if ((r == row && q == col) || !ValidDepth(d[q])) continue;
      const cv::Vec3f e = lab_at(r, q) - c;
      const float e2 = e.dot(e);
      const int r2 = (r - row) * (r - row) + (q - col) * (q - col);
      // Row-major scan: a later pixel wins only when strictly nearer in colour, or equal in
      // colour and strictly nearer in space.
      if (!best || e2 < best_e2 || (e2 == best_e2 && r2 < best_r2)) {
        best = LabMatch{r, q, d[q], 0.f};
        best_e2 = e2, best_r2 = r2;
      }
    }
  }
  if (best) best->delta_e = std::sqrt(best_e2);
  return best;
}

}  // namespace

std::optional<LabMatch> FindLabNeighbour(const cv::Mat& depth_m, const cv::Mat& lab, int row,
                                         int col, int k) {
  CB_CHECK(depth_m.type() == CV_32FC1, "lab_fill: depth must be CV_32FC1 (metres)");
  CB_CHECK(lab.type() == CV_32FC3 && lab.size() == depth_m.size(),
           "lab_fill: lab must be CV_32FC3 of the depth image's size (use BgrToLab)");
  CB_CHECK(k >= 1, "lab_fill: k must be ≥ 1, got " << k);
  CB_CHECK(row >= 0 && col >= 0 && row < depth_m.rows && col < depth_m.cols,
           "lab_fill: pixel (" << row << ", " << col << ") is outside the image");
  return Search(depth_m, row, col, k, [&](int r, int c) { return lab.at<cv::Vec3f>(r, c); });
}

cv::Mat FillInvalidDepth(const cv::Mat& depth_m, const cv::Mat& bgr, int k, int step, int threads,
                         LabFillStats* stats) {
  CB_CHECK(depth_m.type() == CV_32FC1, "lab_fill: depth must be CV_32FC1 (metres)");
  CB_CHECK(bgr.type() == CV_8UC3 && bgr.size() == depth_m.size(),
           "lab_fill: the colour image must be CV_8UC3 of the depth image's size");
  CB_CHECK(k >= 1, "lab_fill: k must be ≥ 1, got " << k);
  CB_CHECK(step >= 1, "lab_fill: step must be ≥ 1, got " << step);
  cv::Mat out = depth_m.clone();
  std::vector<cv::Point> todo;
  for (int r = 0; r < depth_m.rows; r += step) {
    const float* d = depth_m.ptr<float>(r);
    for (int c = 0; c < depth_m.cols; c += step)
      if (!ValidDepth(d[c])) todo.emplace_back(c, r);
  }
  if (stats) *stats = {static_cast<int>(todo.size()), 0};
  if (todo.empty()) return out;
  // The 8-bit conversion of the whole frame (≈ 2 ms at 640 × 480 here, the float one ≈ 7 ms),
  // into a buffer the calling thread keeps: a fresh one costs page faults every frame.
  static thread_local cv::Mat scratch;
  cv::cvtColor(bgr, scratch, cv::COLOR_BGR2Lab);
  const cv::Mat& lab8 = scratch;  // the workers must see this thread's buffer, not their own
  std::atomic<int> filled{0};
  ParallelChunks(
      static_cast<int>(todo.size()), threads,
      [&](int, int b, int e) {
        int fil = 0;
        for (int i = b; i < e; ++i) {
          const cv::Point p = todo[i];
          const auto m = Search(depth_m, p.y, p.x, k,
                                [&](int r, int c) { return FromLab8(lab8.at<cv::Vec3b>(r, c)); });
          if (m) out.at<float>(p.y, p.x) = m->depth_m, ++fil;
        }
        filled += fil;
      },
      32);
  if (stats) stats->filled = filled.load();
  return out;
}

}  // namespace crowdbench::perception::crowd_flow

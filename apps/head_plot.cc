#include "apps/head_plot.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "apps/chart.h"
#include "common/format.h"

namespace crowdbench::apps {
namespace {

const cv::Scalar kInk(40, 40, 40), kCurve(200, 90, 20), kEer(30, 30, 210), kDiagonal(180, 180, 180);

void DrawCurve(cv::Mat* img, const scoring::HeadScore& s) {
  const Chart c{img, {70, 80, 420, 380}, 0, 1, 0, 1};
  c.Axes(Format("heads within %.2f m%s (seed 002, Fig. 6)", s.match_radius_m,
                s.distance == scoring::HeadDistance::kBox ? " of the box" : ""), "recall", "precision", 0.1, 0.1);
  c.Polyline({{0, 0}, {1, 1}}, kDiagonal, 1);  // P = R: the EER lies on it
  std::vector<std::pair<double, double>> points;
  for (const scoring::HeadCurvePoint& p : s.all.points) points.push_back({p.recall, p.precision});
  c.Polyline(points, kCurve);
  const scoring::HeadCurve& a = s.all;
  Chart::LegendEntry(img, {70, 510}, kCurve,
                     Format("%d heads, %d true and %d false positives; AP %s", a.labels, a.true_positives,
                            a.false_positives, a.ap ? Format("%.3f", *a.ap).c_str() : "none"));
  if (a.eer.point) {
    c.Dot(a.eer.point->rate, a.eer.point->rate, kEer, true);
    Chart::LegendEntry(img, {70, 535}, kEer,
                       Format("EER %.1f %% at score %.3f", 100 * a.eer.point->rate, a.eer.point->score_threshold),
                       true);
  } else {
    cv::putText(*img, "no EER:", {70, 540}, cv::FONT_HERSHEY_SIMPLEX, 0.45, kEer, 1, cv::LINE_AA);
    cv::putText(*img, a.eer.why_none, {70, 560}, cv::FONT_HERSHEY_SIMPLEX, 0.4, kEer, 1, cv::LINE_AA);
  }
  cv::putText(*img, "the paper's EER: 87.6 % on KTP, 86.5 % on its own poses (Table I)", {70, 585},
              cv::FONT_HERSHEY_SIMPLEX, 0.4, kInk, 1, cv::LINE_AA);
}

/// Recall per pose: over all detections (ring) and at the EER's cut (filled).
void DrawPoses(cv::Mat* img, const scoring::HeadScore& s) {
  const int n = std::max<int>(1, static_cast<int>(s.by_pose.size()));
  const Chart c{img, {590, 80, 420, 380}, 0, double(n), 0, 1};
  c.Axes("recall per pose", "", "recall", 1, 0.1);
  for (int k = 0; k < static_cast<int>(s.by_pose.size()); ++k) {
    const scoring::HeadGroupScore& g = s.by_pose[k];
    if (g.recall) c.Dot(k + 0.5, *g.recall, kCurve, false);
    if (g.recall_at_eer) c.Dot(k + 0.5, *g.recall_at_eer, kEer, true);
    const cv::Point at = c.P(k + 0.5, 0) + cv::Point(-4, 14);
    cv::Mat label(14, 110, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(label, Format("%s %d", g.name.empty() ? "-" : g.name.c_str(), g.labels), {0, 11},
                cv::FONT_HERSHEY_SIMPLEX, 0.38, kInk, 1, cv::LINE_AA);
    cv::Mat turned;
    cv::rotate(label, turned, cv::ROTATE_90_COUNTERCLOCKWISE);  // read bottom to top
    const cv::Rect into(at.x, at.y, turned.cols, std::min(turned.rows, img->rows - at.y));
    if (into.x + into.width <= img->cols && into.height > 0) turned(cv::Rect(0, 0, into.width, into.height)).copyTo((*img)(into));
  }
  Chart::LegendEntry(img, {590, 620}, kCurve, "recall over all detections", true);
  Chart::LegendEntry(img, {590, 645}, kEer, "recall at the EER's cut", true);
}

}  // namespace

cv::Mat DrawHeadCurve(const std::string& method, const scoring::HeadScore& score) {
  cv::Mat img(670, 1060, CV_8UC3, cv::Scalar(255, 255, 255));
  DrawCurve(&img, score);
  DrawPoses(&img, score);
  cv::putText(img, method, {10, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, kInk, 1, cv::LINE_AA);
  return img;
}

}  // namespace crowdbench::apps

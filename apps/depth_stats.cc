#include "apps/depth_stats.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "common/stats.h"

namespace crowdbench::apps {

std::optional<double> NeighbourCorrelation(const cv::Mat& error) {
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  int n = 0;
  for (int y = 0; y < error.rows; ++y) {
    const double* row = error.ptr<double>(y);
    for (int x = 0; x + 1 < error.cols; ++x) {
      const double a = row[x], b = row[x + 1];
      if (std::isnan(a) || std::isnan(b)) continue;
      sa += a, sb += b, saa += a * a, sbb += b * b, sab += a * b, ++n;
    }
  }
  if (n < 10) return std::nullopt;
  const double cov = sab / n - (sa / n) * (sb / n);
  const double va = saa / n - (sa / n) * (sa / n), vb = sbb / n - (sb / n) * (sb / n);
  if (!(va > 0) || !(vb > 0)) return std::nullopt;
  return cov / std::sqrt(va * vb);
}

std::optional<cv::Mat> PlaneResiduals_m(const cv::Mat& depth_m) {
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atz = Eigen::Vector3d::Zero();
  int n = 0;
  for (int v = 0; v < depth_m.rows; ++v)
    for (int u = 0; u < depth_m.cols; ++u) {
      const double z = depth_m.at<float>(v, u);
      if (!(z > 0)) continue;
      const Eigen::Vector3d a(1.0, u, v);
      ata += a * a.transpose(), atz += a * z, ++n;
    }
  if (n < 10) return std::nullopt;
  const Eigen::Vector3d p = ata.ldlt().solve(atz);
  cv::Mat residual(depth_m.size(), CV_64F, cv::Scalar(NAN));
  for (int v = 0; v < depth_m.rows; ++v)
    for (int u = 0; u < depth_m.cols; ++u) {
      const double z = depth_m.at<float>(v, u);
      if (z > 0) residual.at<double>(v, u) = z - (p[0] + p[1] * u + p[2] * v);
    }
  return residual;
}

std::optional<double> PlaneResidual_m(const cv::Mat& depth_m) {
  const std::optional<cv::Mat> r = PlaneResiduals_m(depth_m);
  if (!r) return std::nullopt;
  double r2 = 0;
  int n = 0;
  for (int v = 0; v < r->rows; ++v)
    for (int u = 0; u < r->cols; ++u) {
      const double e = r->at<double>(v, u);
      if (!std::isnan(e)) r2 += e * e, ++n;
    }
  return std::sqrt(r2 / n);
}

namespace {

// A tile wholly valid whose depth spreads by at most 10 % of its mean; its mean depth.
std::optional<double> SmoothTileDepth(const cv::Mat& tile) {
  double lo = 1e30, hi = 0, sum = 0;
  for (int v = 0; v < tile.rows; ++v)
    for (int u = 0; u < tile.cols; ++u) {
      const double z = tile.at<float>(v, u);
      if (!(z > 0)) return std::nullopt;
      lo = std::min(lo, z), hi = std::max(hi, z), sum += z;
    }
  const double mean = sum / tile.total();
  if (hi - lo > 0.1 * mean) return std::nullopt;
  return mean;
}

}  // namespace

std::vector<PatchBin> PatchNoise(const std::vector<cv::Mat>& frames_m) {
  constexpr int kBins = 9;  // 0.5–1.5 … 8.5–9.5 m
  std::vector<std::vector<double>> residuals(kBins), correlations(kBins);
  for (const cv::Mat& depth : frames_m)
    for (int y = 0; y + kPatch_px <= depth.rows; y += kPatch_px)
      for (int x = 0; x + kPatch_px <= depth.cols; x += kPatch_px) {
        const cv::Mat tile = depth(cv::Rect(x, y, kPatch_px, kPatch_px));
        const std::optional<double> mean = SmoothTileDepth(tile);
        if (!mean || *mean < 0.5 || *mean >= 0.5 + kBins) continue;
        const std::optional<cv::Mat> r = PlaneResiduals_m(tile);
        const std::optional<double> rms = PlaneResidual_m(tile);
        const std::optional<double> rho = r ? NeighbourCorrelation(*r) : std::nullopt;
        if (!rms || !rho) continue;  // a tile of equal values (a lattice step) has no spread
        const int bin = static_cast<int>(*mean - 0.5);
        residuals[bin].push_back(*rms), correlations[bin].push_back(*rho);
      }
  std::vector<PatchBin> out;
  for (int b = 0; b < kBins; ++b) {
    if (residuals[b].empty()) continue;
    out.push_back({0.5 + b, 1.5 + b, static_cast<int>(residuals[b].size()), Median(residuals[b]),
                   Median(correlations[b])});
  }
  return out;
}

namespace {

// The border's margins: how many rows (columns) from each side are each ≥ 90 % invalid.
cv::Rect InsideTheBorder(const cv::Mat& invalid) {
  auto mostly_invalid = [](const cv::Mat& line) {
    return cv::countNonZero(line) >= 0.9 * static_cast<double>(line.total());
  };
  int top = 0, bottom = invalid.rows, left = 0, right = invalid.cols;
  while (top < bottom && mostly_invalid(invalid.row(top))) ++top;
  while (bottom > top && mostly_invalid(invalid.row(bottom - 1))) --bottom;
  while (left < right && mostly_invalid(invalid.col(left))) ++left;
  while (right > left && mostly_invalid(invalid.col(right - 1))) --right;
  return {left, top, right - left, bottom - top};
}

}  // namespace

HoleStats Holes(const cv::Mat& depth_m) {
  HoleStats h;
  const cv::Mat invalid = (depth_m > 0) == 0;  // NaN compares false: invalid
  const double image = static_cast<double>(invalid.total());
  h.invalid_share = cv::countNonZero(invalid) / image;
  const cv::Rect inside = InsideTheBorder(invalid);
  if (inside.area() == 0) {
    h.border_share = 1.0;
    return h;
  }
  h.border_share = 1.0 - inside.area() / image;
  const cv::Mat in = invalid(inside);
  h.inside_invalid_share = cv::countNonZero(in) / static_cast<double>(inside.area());
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(in, labels, stats, centroids, 8);
  int isolated = 0;
  for (int k = 1; k < n; ++k) {
    const int x = stats.at<int>(k, cv::CC_STAT_LEFT), y = stats.at<int>(k, cv::CC_STAT_TOP);
    const int w = stats.at<int>(k, cv::CC_STAT_WIDTH), hh = stats.at<int>(k, cv::CC_STAT_HEIGHT);
    const int area = stats.at<int>(k, cv::CC_STAT_AREA);
    const bool enclosed = x > 0 && y > 0 && x + w < in.cols && y + hh < in.rows;
    if (enclosed && area <= kIsolatedHole_px) isolated += area;
  }
  const int valid = inside.area() - cv::countNonZero(in);
  h.isolated_per_valid = valid > 0 ? static_cast<double>(isolated) / valid : 0.0;
  return h;
}

namespace {

constexpr double kEdgeJump = 0.10;    // two depths more than this share apart
constexpr int kMaxEdgeRun_px = 60;

struct EdgeTally {
  std::vector<double> shadow_runs, shadow_geometry_shares, other_runs;
  int flying = 0, flying_outer = 0, flying_middle = 0;
  double valid = 0;
};

// One row: the runs of invalid pixels at each jump, and the flying pixels.
void TallyRow(const float* z, int w, double focal_px, double baseline_m, EdgeTally* t) {
  int last = -1;
  for (int c = 0; c < w; ++c) {
    if (!(z[c] > 0)) continue;
    t->valid += 1;
    if (last >= 0) {
      const double a = z[last], b = z[c], near = std::min(a, b), far = std::max(a, b);
      const int run = c - last - 1;
      if (far > (1 + kEdgeJump) * near && run <= kMaxEdgeRun_px) {
        if (a > b) {  // the far surface on the left: the projector's shadow side
          t->shadow_runs.push_back(run);
          const double geometry_px = baseline_m * focal_px * (1 / near - 1 / far);
          if (geometry_px >= 3) t->shadow_geometry_shares.push_back(run / geometry_px);
        } else {
          t->other_runs.push_back(run);
        }
      }
    }
    if (last == c - 1 && c + 1 < w && z[c + 1] > 0) {
      const double l = z[c - 1], r = z[c + 1], near = std::min(l, r), far = std::max(l, r);
      const double gap = far - near;
      if (far > (1 + kEdgeJump) * near && z[c] > near + 0.02 * gap && z[c] < far - 0.02 * gap) {
        const double alpha = (z[c] - near) / gap;
        ++t->flying;
        (alpha < 1.0 / 3 || alpha > 2.0 / 3 ? t->flying_outer : t->flying_middle) += 1;
      }
    }
    last = c;
  }
}

}  // namespace

EdgeStats Edges(const std::vector<cv::Mat>& frames_m, double focal_px, double baseline_m) {
  EdgeTally t;
  for (const cv::Mat& depth : frames_m)
    for (int r = 0; r < depth.rows; ++r) TallyRow(depth.ptr<float>(r), depth.cols, focal_px, baseline_m, &t);
  EdgeStats e;
  e.shadow_side_edges = static_cast<int>(t.shadow_runs.size());
  e.other_side_edges = static_cast<int>(t.other_runs.size());
  if (!t.shadow_runs.empty()) e.shadow_side_run_px = Median(t.shadow_runs);
  if (!t.shadow_geometry_shares.empty()) e.shadow_side_geometry = Median(t.shadow_geometry_shares);
  if (!t.other_runs.empty()) {
    double sum = 0;
    int clean = 0;
    for (double run : t.other_runs) sum += run, clean += run == 0;
    e.other_side_run_px = sum / t.other_runs.size();
    e.other_side_clean_share = static_cast<double>(clean) / t.other_runs.size();
  }
  if (t.valid > 0) e.flying_per_1000 = 1000.0 * t.flying / t.valid;
  if (t.flying_middle > 0) e.flying_outer_per_middle = 0.5 * t.flying_outer / t.flying_middle;
  return e;
}

RangeStats Range(const std::vector<cv::Mat>& frames_m) {
  // A histogram of 1 mm bins to 20 m (farther in the last): memory bounded whatever the frames.
  constexpr double kBin_m = 1e-3;
  constexpr int kBins = 20000;
  std::vector<int64_t> count(kBins, 0);
  int64_t valid = 0, beyond = 0;
  for (const cv::Mat& depth : frames_m)
    for (int r = 0; r < depth.rows; ++r) {
      const float* row = depth.ptr<float>(r);
      for (int c = 0; c < depth.cols; ++c) {
        if (!(row[c] > 0)) continue;
        ++valid, beyond += row[c] > 6.0f;
        ++count[std::min(kBins - 1, static_cast<int>(row[c] / kBin_m))];
      }
    }
  RangeStats out;
  if (valid == 0) return out;
  out.beyond_6m_share = static_cast<double>(beyond) / valid;
  // The bin holding the value of rank q (0-based) among the sorted valid depths, at its centre.
  auto quantile = [&](double q) {
    const int64_t rank = static_cast<int64_t>(q * (valid - 1));
    int64_t seen = 0;
    for (int b = 0; b < kBins; ++b)
      if ((seen += count[b]) > rank) return (b + 0.5) * kBin_m;
    return kBins * kBin_m;
  };
  out.median_m = quantile(0.5);
  out.p999_m = quantile(0.999);
  return out;
}

}  // namespace crowdbench::apps

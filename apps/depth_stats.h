#pragma once
// Statistics of depth images that compare a sensor model with real frames: how the depth
// error is shaped in space, where depth is missing, what lies between two surfaces and how far
// the sensor reaches. Used by `crowdbench sensor-check` on the bench's own walls and by
// `crowdbench sensor-compare` on a user's frames beside the bench's. Definitions:
// docs/sensor.md, "Comparing with your own sensor".

#include <optional>
#include <opencv2/core.hpp>
#include <vector>

namespace crowdbench::apps {

/// Pearson correlation of horizontally neighbouring values of `error` (CV_64F; NaN: no value),
/// over every pair with both values. Empty with fewer than 10 pairs or no spread.
std::optional<double> NeighbourCorrelation(const cv::Mat& error);

/// RMS of the residual after a least-squares fit z = a + b u + c v to the valid pixels (> 0) of
/// `depth_m` (CV_32F, metres; u, v the pixel's column and row). Empty with fewer than 10 valid
/// pixels.
std::optional<double> PlaneResidual_m(const cv::Mat& depth_m);
/// The residual image of that fit (CV_64F, NaN where invalid), or empty as above.
std::optional<cv::Mat> PlaneResiduals_m(const cv::Mat& depth_m);

/// The spatial noise of a frame without its truth: 15 × 15 px tiles that are wholly valid and
/// smooth (depth spread within 10 % of their mean, so no silhouette edge) get a plane fit;
/// per depth bin, the median of their residual RMS and of the lag-1 correlation of their
/// residuals.
struct PatchBin {
  double lo_m = 0, hi_m = 0;
  int patches = 0;
  double residual_m = 0;    ///< median over the bin's tiles
  double correlation = 0;   ///< median over the bin's tiles
};
inline constexpr int kPatch_px = 15;
/// Bins of 1 m from 0.5 m (0.5–1.5, 1.5–2.5, …, 8.5–9.5 m), those with tiles only.
std::vector<PatchBin> PatchNoise(const std::vector<cv::Mat>& frames_m);

/// Where depth is missing. The border: the widest margins on each side whose rows (columns) are
/// each ≥ 90 % invalid (a depth image registered into a colour camera has one). Inside it:
/// isolated holes, invalid 8-connected components of at most kIsolatedHole_px pixels wholly
/// surrounded by valid ones, per valid pixel; and every other invalid pixel.
inline constexpr int kIsolatedHole_px = 4;
struct HoleStats {
  double invalid_share = 0;   ///< of the image
  double border_share = 0;    ///< of the image
  double inside_invalid_share = 0;  ///< of the pixels inside the border
  double isolated_per_valid = 0;    ///< isolated-hole pixels per valid pixel
};
HoleStats Holes(const cv::Mat& depth_m);

/// Silhouette edges along rows: a valid pixel, a run of L ≥ 0 invalid ones, a valid pixel, the
/// two depths more than 10 % apart (runs of more than 60 px are not an edge's). The far surface
/// on the left is the side where a Kinect v1's projector (at +x) casts its shadow; on the right
/// the other side. The shadow side's run is also given as a share of the projector geometry
/// b f (1/z_near − 1/z_far), where that is at least 3 px wide. Flying pixels: valid pixels whose
/// row neighbours are valid and more than 10 % apart and whose depth lies between theirs, at
/// least 2 % of the gap from each: per 1000 valid pixels, and how many fall in the outer thirds
/// of the gap per one in the middle third.
struct EdgeStats {
  int shadow_side_edges = 0, other_side_edges = 0;
  double shadow_side_run_px = 0;      ///< median
  double shadow_side_geometry = 0;    ///< median run ÷ geometry (0: no edge wide enough)
  double other_side_run_px = 0;       ///< mean
  double other_side_clean_share = 0;  ///< of the other-side edges, with no invalid pixel
  double flying_per_1000 = 0;
  double flying_outer_per_middle = 0;  ///< 0 without flying pixels in the middle third
};
EdgeStats Edges(const std::vector<cv::Mat>& frames_m, double focal_px, double baseline_m);

/// How far the sensor reaches: the share of valid pixels beyond 6 m, the median and the 99.9th
/// percentile of the valid depth (to the millimetre).
struct RangeStats {
  double beyond_6m_share = 0;
  double median_m = 0;
  double p999_m = 0;
};
RangeStats Range(const std::vector<cv::Mat>& frames_m);

}  // namespace crowdbench::apps

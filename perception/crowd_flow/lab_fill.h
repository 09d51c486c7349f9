#pragma once
// Invalid-depth fill by colour similarity (seed 000, Sec. 3.2; Alg. 1 "Replace invalid NaN points
// from pc_start and pc_end with valid points").
//
// Input:  depth image in metres (CV_32FC1; 0 or NaN = invalid) and the registered colour image
//         (CV_8UC3, BGR) of the same size; a pixel (row, col) and the search radius k (px).
// Output: the depth of the valid-depth pixel within the (2k+1) × (2k+1) window whose CIE L*a*b*
//         colour is nearest (Euclidean, i.e. CIE76 ΔE) to the pixel's, or nothing when the
//         window holds no valid depth. "An invalid depth point always has a valid RGB value";
//         L*a*b* because distances there approximate perceived colour difference (Sec. 3.2).
//
// Ties in ΔE go to the spatially nearer pixel, then to the first in row-major order.
// Only pixels valid in the input donate depth: a filled pixel never feeds another.

#include <opencv2/core.hpp>

#include <cmath>
#include <optional>

namespace crowdbench::perception::crowd_flow {

/// CV_8UC3 BGR → CV_32FC3 L*a*b* in CIE units (L* in [0, 100], a*, b* in [−128, 127]), through
/// OpenCV's 8-bit conversion (sRGB, D65) undone to CIE units: its L*·255/100 and a*, b* + 128
/// would skew distances if used as they are. Resolution 0.4 in L*, 1 in a* and b*: far below
/// the colour differences that pick a donor, and 3× faster than the float conversion.
cv::Mat BgrToLab(const cv::Mat& bgr);

struct LabMatch {
  int row = 0, col = 0;  ///< The donor pixel.
  float depth_m = 0;
  float delta_e = 0;     ///< Its colour distance to the filled pixel.
};

/// The donor for pixel (row, col) among the valid-depth pixels within radius k (k ≥ 1), the
/// pixel itself excluded; nullopt when there is none. @pre lab = BgrToLab(bgr).
std::optional<LabMatch> FindLabNeighbour(const cv::Mat& depth_m, const cv::Mat& lab, int row,
                                         int col, int k);

/// True when the depth value is usable (finite and > 0).
inline bool ValidDepth(float d) { return std::isfinite(d) && d > 0; }

struct LabFillStats {
  int invalid = 0;  ///< Invalid pixels visited.
  int filled = 0;   ///< Of those, given a donor's depth.
};

/// A copy of depth_m with every invalid pixel on the step grid (rows and columns multiples of
/// step: Alg. 1 samples every n-th row and column) replaced by its donor's depth; the same donor
/// as FindLabNeighbour. The searches run on `threads` threads; the result does not depend on it.
cv::Mat FillInvalidDepth(const cv::Mat& depth_m, const cv::Mat& bgr, int k, int step = 1,
                         int threads = 2, LabFillStats* stats = nullptr);

}  // namespace crowdbench::perception::crowd_flow

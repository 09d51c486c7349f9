#pragma once
// The HOG descriptor of PCL's person classifier (pcl::people::PersonClassifier<pcl::RGB>::
// evaluate, Munaro & Menegatti, seed 002's ref. [8]), computed exactly as evaluate computes it
// before its dot product with the SVM weights, so that an SVM trained on these descriptors
// means the same to PCL.
//
// How evaluate cuts and scales the crop (pcl/people/impl/person_classifier.hpp, PCL 1.13):
//   1. The app projects the cluster's theoretical top (getTTop), bottom (getTBottom) and centre
//      (getTCenter, their 3D midpoint) through the intrinsics: pixels top, bottom, centre.
//      The person's height in pixels is h = bottom.y − top.y (x is not used), the window's
//      centre is the projected 3D midpoint (xc, yc) = centre — not the midpoint of the pixels.
//   2. evaluate(h, xc, yc): the person fills 3/4 of the window's height (window 64 × 128):
//        height = round(h / 0.75)            = floor(h·128 / (0.75·128) + 0.5)
//        width  = round(h · 64 / 96)         = floor(h·64 / (0.75·128) + 0.5)
//        xmin   = floor(xc − (width / 2) + 0.5),  ymin = floor(yc − (height / 2) + 0.5)
//      with width / 2 and height / 2 integer divisions (C++ int / int): the crop is the
//      rectangle [xmin, xmin + width) × [ymin, ymin + height) in pixels (0 = first pixel).
//      height ≤ 0: no crop (evaluate returns NaN).
//   3. copyMakeBorder: the crop's part outside the image is black (0, 0, 0).
//   4. resize to 64 × 128 by PersonClassifier::resize, not OpenCV's: output pixel (row i, col j)
//      reads the crop at (a, b) = (i·H/128, j·W/64) and mixes three neighbours, not four, with
//      the row weights swapped — (1 − wa)·[(1 − wb)·P(⌈a⌉, ⌊b⌋) + wb·P(⌊a⌋, ⌈b⌉)] +
//      wa·[(1 − wb)·P(⌊a⌋, ⌊b⌋) + wb·P(⌊a⌋, ⌈b⌉)], wa = a − ⌊a⌋, wb = b − ⌊b⌋, truncated to
//      integers — and leaves black a pixel whose ⌈a⌉ or ⌈b⌉ falls outside the crop (the last
//      row or column of a crop under 128 rows or 64 columns). cv::resize gives other values.
//   5. floats r/255, g/255, b/255 in three planes (R, G, B), each plane column-major
//      (index row + 128·col), handed to pcl::people::HOG::compute with its defaults: 64 × 128,
//      3 channels, 8-px cells, 9 orientations, soft binning, block normalisation clipped at 0.2,
//      the cells of the border dropped: 9 · 4 · (8 − 2) · (16 − 2) = 3024 values.
// This file does 3 with the same arithmetic and calls PCL's own resize and HOG for 4 and 5.

#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <vector>

#include "render/intrinsics.h"

namespace crowdbench::perception::pcl_people {

inline constexpr int kWindowWidth = 64;    ///< PersonClassifier's window (its file's window_width)
inline constexpr int kWindowHeight = 128;  ///< (window_height); pcl::people::HOG's fixed size
/// pcl::people::HOG::compute's descriptor length with its defaults.
inline constexpr int kHogLength = 9 * 4 * (kWindowWidth / 8 - 2) * (kWindowHeight / 8 - 2);
static_assert(kHogLength == 3024);

using HogDescriptor = std::vector<float>;

/// What PersonClassifier::evaluate(height, xc, yc, image) is given.
struct PersonWindow {
  float height_px = 0;  ///< The person's height in pixels (3/4 of the window's).
  float xc_px = 0;      ///< The window's centre (pixels, 0 = the first pixel's centre).
  float yc_px = 0;
};

/// The app's window: from the projections of the cluster's theoretical top, bottom and centre
/// (evaluate(image, bottom, top, centroid, vertical = false)).
PersonWindow WindowOfProjections(const Eigen::Vector2f& top_px, const Eigen::Vector2f& bottom_px,
                                 const Eigen::Vector2f& centre_px);

/// The app's window for a person standing at `feet_C` (their point on the floor, below the head
/// top) whose head top is `head_top_C`, both in the optical frame C: the two and their 3D
/// midpoint projected through `k`, as the app projects TBottom, TTop and TCenter.
PersonWindow WindowOfPerson(const Eigen::Vector3d& feet_C, const Eigen::Vector3d& head_top_C,
                            const render::Intrinsics& k);

/// The window for a person whose head top is at pixel `head_top_px` and whose feet are at
/// `feet_px`: h = feet.y − head_top.y, centre = the pixels' midpoint (the app projects the 3D
/// midpoint instead, a little lower in the image for a camera above mid-height: WindowOfPerson).
PersonWindow WindowOfHeadAndFeet(const Eigen::Vector2f& head_top_px, const Eigen::Vector2f& feet_px);

/// The window for a whole-body box (x0, y0, x1, y1 inclusive, as Detection::box_px): the
/// person spans the box's rows, h = y1 − y0 + 1 (from the top edge of row y0 to the bottom
/// edge of row y1), centre = the box's centre ((x0 + x1)/2, (y0 + y1)/2).
PersonWindow WindowOfBox(const Eigen::Vector4i& box_px);

/// The pixel rectangle evaluate cuts for `window` (it may reach outside the image).
struct CropRect {
  int x = 0, y = 0;           ///< xmin, ymin
  int width = 0, height = 0;  ///< height ≤ 0: no crop
};
CropRect CropOf(const PersonWindow& window);

/// Largest crop ComputeHog cuts (evaluate would cut any, black border and all): 2^24 pixels,
/// a window of about 5800 × 2900 px, a person 4350 px tall (1.75 m seen 23 cm from a
/// 640 × 480 Kinect).
inline constexpr double kMaxCropPixels = 1 << 24;

/// PersonClassifier::evaluate's descriptor of `window` in `bgr` (CV_8UC3, BGR as the bench's
/// images; PCL's RGB order is restored inside). Empty when CropOf(window).height ≤ 0, where
/// evaluate returns NaN, or when the crop has more than kMaxCropPixels.
/// @throws Error when `bgr` is not a non-empty CV_8UC3 image.
HogDescriptor ComputeHog(const cv::Mat& bgr, const PersonWindow& window);

/// The same descriptor of an already cut crop (any size, CV_8UC3 BGR, black where it left the
/// image): resized to 64 × 128 by PCL's resize, then HOG.
HogDescriptor ComputeHogOfCrop(const cv::Mat& crop_bgr);

/// pcl::people::HOG fills a static table on its first use without a lock; this fills it once
/// (std::call_once) so that threads may then compute descriptors, or run PCL's app, at once.
/// The functions above and PclPeople's constructor call it.
void WarmUpPclHog();

}  // namespace crowdbench::perception::pcl_people

#pragma once
// Depth registered into the colour camera, as a Kinect v1 driver's registration mode gives it
// (OpenNI's depth_registration): the IR camera's measured depth mapped into the colour camera
// beside it. Definitions and figures: docs/sensor.md, "Registration".

#include <opencv2/core.hpp>

#include "render/intrinsics.h"

namespace crowdbench::render {

/// Maps each measured depth pixel of the IR camera (`depth_m`, CV_32F, 0 = invalid; `reason`,
/// CV_8U InvalidReason) into the colour camera at +offset_x_m along the IR camera's x axis, same
/// orientation (planar depth unchanged), to the colour pixels whose centres its footprint covers
/// (one or none where the colour camera sees coarser, several where it sees finer); where several
/// land, the nearest depth wins (a z-buffer), as the drivers do. A colour pixel that no
/// valid pixel reaches takes the reason of the nearest invalid pixel mapped there by its ideal
/// depth (`ideal_m`), or kRegistration where none is: outside the IR camera's view, or hidden
/// from it behind a nearer surface (the colour camera's own parallax).
void RegisterDepth(const cv::Mat& depth_m, const cv::Mat& reason, const cv::Mat& ideal_m,
                   const Intrinsics& ir, const Intrinsics& color, double offset_x_m,
                   cv::Mat* registered_m, cv::Mat* registered_reason);

}  // namespace crowdbench::render

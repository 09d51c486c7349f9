#include <limits>

#include "common/parallel.h"
#include "render/sensor_frame.h"

namespace crowdbench::render {

void BuildCloud(const cv::Mat& depth_m, const cv::Mat& bgr, const Intrinsics& k,
                pcl::PointCloud<pcl::PointXYZRGB>* cloud) {
  cloud->width = depth_m.cols;
  cloud->height = depth_m.rows;
  cloud->is_dense = false;
  cloud->points.resize(static_cast<size_t>(depth_m.cols) * depth_m.rows);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inv_fx = static_cast<float>(1.0 / k.fx), inv_fy = static_cast<float>(1.0 / k.fy);
  const float cx = static_cast<float>(k.cx), cy = static_cast<float>(k.cy);
  ParallelRows(depth_m.rows, [&](int row_begin, int row_end) {
  for (int r = row_begin; r < row_end; ++r) {
    const float* z = depth_m.ptr<float>(r);
    const cv::Vec3b* c = bgr.ptr<cv::Vec3b>(r);
    pcl::PointXYZRGB* p = cloud->points.data() + static_cast<size_t>(r) * depth_m.cols;
    const float y_over_z = (r - cy) * inv_fy;
    for (int u = 0; u < depth_m.cols; ++u) {
      pcl::PointXYZRGB& pt = p[u];
      pt.b = c[u][0], pt.g = c[u][1], pt.r = c[u][2], pt.a = 255;
      if (z[u] > 0.0f) {
        pt.x = (u - cx) * inv_fx * z[u];
        pt.y = y_over_z * z[u];
        pt.z = z[u];
      } else {
        pt.x = pt.y = pt.z = nan;
      }
    }
  }
  });
}

}  // namespace crowdbench::render

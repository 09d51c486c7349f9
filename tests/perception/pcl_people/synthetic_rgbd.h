#pragma once
// A small RGB-D ray caster for the pcl_people tests: a tiled floor (z = 0), a textured back wall
// (x = wall_x) and standing people made of vertical cylinders (legs, torso, arms, neck) and a
// sphere (head), seen by a pinhole camera. It gives the sensor frame PCL's app works on: the
// colour image, planar depth, and the organised XYZRGB cloud in the optical frame (render::
// BuildCloud), NaN where nothing is hit within 10 m.

#include <opencv2/core.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <vector>

#include "common/rng.h"
#include "render/intrinsics.h"
#include "render/sensor_frame.h"

namespace crowdbench::perception::pcl_people::synthetic {

inline constexpr double kNoHit = std::numeric_limits<double>::infinity();

struct Person {
  Eigen::Vector2d floor_W{0, 0};
  double height_m = 1.75;  ///< Top of the head.
  cv::Vec3b shirt{40, 40, 160}, trousers{60, 50, 40}, skin{120, 150, 200}, hair{20, 25, 30};
  double scale() const { return height_m / 1.75; }
  double head_radius_m() const { return 0.105 * scale(); }
  /// The centre of the head sphere.
  Eigen::Vector3d head_W() const {
    return {floor_W.x(), floor_W.y(), height_m - head_radius_m()};
  }
};

struct Room {
  double wall_x = 7.5;    ///< The back wall's plane (facing −x); infinite: none.
  double wall_height_m = 3.0;
  bool floor = true;
  std::vector<Person> people;
  uint64_t texture_seed = 1;  ///< The wall's posters and the floor's tiles.
};

/// A camera at `position_W` looking along the world's +x turned by `yaw_deg` about z, tilted
/// down by `pitch_deg`: optical frame x right, y down, z forward.
inline Eigen::Isometry3d CameraPose(const Eigen::Vector3d& position_W, double yaw_deg,
                                    double pitch_deg) {
  const double yaw = yaw_deg * M_PI / 180, pitch = pitch_deg * M_PI / 180;
  const Eigen::Vector3d f(std::cos(yaw) * std::cos(pitch), std::sin(yaw) * std::cos(pitch),
                          -std::sin(pitch));
  const Eigen::Vector3d x(std::sin(yaw), -std::cos(yaw), 0);
  const Eigen::Vector3d y = f.cross(x);
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear().col(0) = x;
  X_WC.linear().col(1) = y;
  X_WC.linear().col(2) = f;
  X_WC.translation() = position_W;
  return X_WC;
}

inline render::Intrinsics Kinect() { return render::Intrinsics::FromFovy(45.6, 640, 480); }

namespace internal {

inline double HitSphere(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& o,
                        const Eigen::Vector3d& d) {
  const Eigen::Vector3d oc = o - c;
  const double b = oc.dot(d), disc = b * b - (oc.squaredNorm() - r * r);
  if (disc < 0) return kNoHit;
  const double t = -b - std::sqrt(disc);
  return t > 1e-9 ? t : kNoHit;
}

// A vertical cylinder about (cx, cy) from z0 to z1, its side and its top.
inline double HitCylinder(double cx, double cy, double r, double z0, double z1,
                          const Eigen::Vector3d& o, const Eigen::Vector3d& d, bool* top) {
  double best = kNoHit;
  const double ox = o.x() - cx, oy = o.y() - cy;
  const double a = d.x() * d.x() + d.y() * d.y(), b = ox * d.x() + oy * d.y(),
               c = ox * ox + oy * oy - r * r;
  if (a > 1e-12) {
    const double disc = b * b - a * c;
    if (disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / a;
      const double z = o.z() + t * d.z();
      if (t > 1e-9 && z >= z0 && z <= z1) best = t, *top = false;
    }
  }
  if (std::abs(d.z()) > 1e-12) {
    const double t = (z1 - o.z()) / d.z();
    const double x = ox + t * d.x(), y = oy + t * d.y();
    if (t > 1e-9 && t < best && x * x + y * y <= r * r) best = t, *top = true;
  }
  return best;
}

inline uint64_t Hash(int64_t a, int64_t b, uint64_t seed) {
  return Mix64(seed ^ Mix64(static_cast<uint64_t>(a) * 0x9E3779B97F4A7C15ull ^
                            static_cast<uint64_t>(b)));
}

inline cv::Vec3b Scale(const cv::Vec3b& c, double s) {
  return {cv::saturate_cast<uchar>(c[0] * s), cv::saturate_cast<uchar>(c[1] * s),
          cv::saturate_cast<uchar>(c[2] * s)};
}

// The floor: 0.5 m tiles of random brightness with a thin grout line.
inline cv::Vec3b FloorColour(const Eigen::Vector3d& p, uint64_t seed) {
  const double u = p.x() / 0.5, v = p.y() / 0.5;
  const int64_t i = static_cast<int64_t>(std::floor(u)), j = static_cast<int64_t>(std::floor(v));
  if (u - i < 0.04 || v - j < 0.04) return {70, 70, 70};
  const int g = 120 + static_cast<int>(Hash(i, j, seed) % 60);
  return {static_cast<uchar>(g - 20), static_cast<uchar>(g), static_cast<uchar>(g + 10)};
}

// The wall: a smooth colour wash with 0.8 m × 0.6 m cells of posters (or none) on it.
inline cv::Vec3b WallColour(const Eigen::Vector3d& p, uint64_t seed) {
  const double y = p.y(), z = p.z();
  cv::Vec3b c(static_cast<uchar>(150 + 30 * std::sin(1.3 * y)),
              static_cast<uchar>(160 + 25 * std::sin(0.9 * z + 1.0)),
              static_cast<uchar>(170 + 20 * std::sin(0.7 * y + 2.1 * z)));
  const int64_t i = static_cast<int64_t>(std::floor(y / 0.8)), j = static_cast<int64_t>(std::floor(z / 0.6));
  const uint64_t h = Hash(i, j, seed + 17);
  if (h % 3 == 0) {  // a poster inset in its cell
    const double fy = y / 0.8 - i, fz = z / 0.6 - j;
    if (fy > 0.15 && fy < 0.85 && fz > 0.15 && fz < 0.85)
      c = cv::Vec3b(static_cast<uchar>(h >> 8), static_cast<uchar>(h >> 16), static_cast<uchar>(h >> 24));
  }
  return c;
}

}  // namespace internal

/// The frame the camera at X_WC sees (intrinsics `k`).
inline render::SensorFrame Render(const Room& room, const Eigen::Isometry3d& X_WC,
                                  const render::Intrinsics& k = Kinect()) {
  using internal::HitCylinder;
  using internal::HitSphere;
  render::SensorFrame frame;
  frame.intrinsics = k;
  frame.X_WC = X_WC;
  frame.bgr = cv::Mat(k.height, k.width, CV_8UC3, cv::Scalar(0, 0, 0));
  frame.depth_m = cv::Mat(k.height, k.width, CV_32F, cv::Scalar(0));
  const Eigen::Vector3d o = X_WC.translation();
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d = (X_WC.linear() * k.Unproject(u, v, 1.0)).normalized();
      double best = kNoHit;
      cv::Vec3b colour(0, 0, 0);
      Eigen::Vector3d normal(0, 0, 1);
      if (room.floor && d.z() < -1e-9) {
        const double t = -o.z() / d.z();
        if (t > 1e-9) best = t, colour = internal::FloorColour(o + t * d, room.texture_seed);
      }
      if (std::isfinite(room.wall_x) && d.x() > 1e-9) {
        const double t = (room.wall_x - o.x()) / d.x();
        const Eigen::Vector3d p = o + t * d;
        if (t > 1e-9 && t < best && p.z() <= room.wall_height_m && p.z() >= 0)
          best = t, colour = internal::WallColour(p, room.texture_seed), normal = {-1, 0, 0};
      }
      for (const Person& person : room.people) {
        const double s = person.scale();
        const double px = person.floor_W.x(), py = person.floor_W.y();
        // Skip rays that miss the person's bounding cylinder.
        bool top = false;
        if (HitCylinder(px, py, 0.35 * s, 0, person.height_m, o, d, &top) == kNoHit &&
            (Eigen::Vector2d(o.x() - px, o.y() - py).norm() > 0.35 * s))
          continue;
        struct Part {
          double dy, r, z0, z1;
          cv::Vec3b colour;
        };
        const Part parts[] = {
            {-0.1, 0.07, 0.0, 0.86, person.trousers}, {0.1, 0.07, 0.0, 0.86, person.trousers},
            {-0.07, 0.12, 0.84, 1.45, person.shirt},  {0.07, 0.12, 0.84, 1.45, person.shirt},
            {-0.24, 0.045, 0.80, 1.42, person.shirt}, {0.24, 0.045, 0.80, 1.42, person.shirt},
            {0.0, 0.05, 1.44, 1.56, person.skin}};
        for (const Part& part : parts) {
          const double cy = py + part.dy * s;
          const double t = HitCylinder(px, cy, part.r * s, part.z0 * s, part.z1 * s, o, d, &top);
          if (t < best) {
            best = t, colour = part.colour;
            const Eigen::Vector3d p = o + t * d;
            normal = top ? Eigen::Vector3d(0, 0, 1)
                         : Eigen::Vector3d(p.x() - px, p.y() - cy, 0).normalized();
          }
        }
        const Eigen::Vector3d c = person.head_W();
        const double t = HitSphere(c, person.head_radius_m(), o, d);
        if (t < best) {
          best = t;
          const Eigen::Vector3d p = o + t * d;
          normal = (p - c).normalized();
          colour = p.z() > c.z() + 0.03 * s || p.x() > c.x() ? person.hair : person.skin;
        }
      }
      if (!std::isfinite(best)) continue;
      const Eigen::Vector3d p_C = X_CW * (o + best * d);
      if (p_C.z() > 10.0) continue;
      frame.bgr.at<cv::Vec3b>(v, u) = internal::Scale(colour, 0.55 + 0.45 * std::abs(normal.dot(d)));
      frame.depth_m.at<float>(v, u) = static_cast<float>(p_C.z());
    }
  }
  frame.cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>();
  render::BuildCloud(frame.depth_m, frame.bgr, k, frame.cloud.get());
  return frame;
}

}  // namespace crowdbench::perception::pcl_people::synthetic

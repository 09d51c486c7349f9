#pragma once
// A small ray caster for the head detector's tests: spheres, capsules, boxes and planes in the
// world frame (z up) seen by a pinhole depth camera, giving an organised cloud in the optical
// frame (x right, y down, z forward; NaN where nothing is hit) with Kinect-like axial noise,
// mostly spatially correlated, and disparity quantisation.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <vector>

#include "common/rng.h"
#include "render/intrinsics.h"

namespace crowdbench::perception::head_detector::synthetic {

inline constexpr double kNoHit = std::numeric_limits<double>::infinity();

struct Sphere {
  Eigen::Vector3d c;
  double r;
};
struct Capsule {
  Eigen::Vector3d a, b;
  double r;
};
/// A cylinder with flat ends (a pillar, a pole).
struct Cylinder {
  Eigen::Vector3d a, b;
  double r;
};
struct Box {
  Eigen::Isometry3d X_WB;  ///< Centre and axes.
  Eigen::Vector3d half;
};
struct Plane {
  Eigen::Vector3d n;  ///< n·p + d = 0, n unit.
  double d;
};

/// Primitives with a bounding sphere (rays that miss it skip them).
struct Object {
  std::vector<Sphere> spheres;
  std::vector<Capsule> capsules;
  std::vector<Box> boxes;
  std::vector<Cylinder> cylinders;
  Eigen::Vector3d bound_c{0, 0, 0};
  double bound_r = kNoHit;  ///< Infinite: always tested.
};

inline double HitSphere(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& o,
                        const Eigen::Vector3d& d) {
  const Eigen::Vector3d oc = o - c;
  const double b = oc.dot(d), cc = oc.squaredNorm() - r * r, disc = b * b - cc;
  if (disc < 0) return kNoHit;
  const double s = std::sqrt(disc);
  if (-b - s > 1e-9) return -b - s;
  if (-b + s > 1e-9) return -b + s;
  return kNoHit;
}

inline double HitCapsule(const Capsule& k, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  // Infinite cylinder about the segment, kept where the hit projects inside it; then the caps.
  const Eigen::Vector3d ab = k.b - k.a;
  const double len = ab.norm();
  const Eigen::Vector3d u = ab / len;
  const Eigen::Vector3d ao = o - k.a;
  const Eigen::Vector3d dp = d - d.dot(u) * u, op = ao - ao.dot(u) * u;
  const double A = dp.squaredNorm(), B = 2 * dp.dot(op), C = op.squaredNorm() - k.r * k.r;
  double best = kNoHit;
  if (A > 1e-12) {
    const double disc = B * B - 4 * A * C;
    if (disc >= 0) {
      const double t = (-B - std::sqrt(disc)) / (2 * A);
      const double s = (ao + t * d).dot(u);
      if (t > 1e-9 && s >= 0 && s <= len) best = t;
    }
  }
  best = std::min(best, HitSphere(k.a, k.r, o, d));
  best = std::min(best, HitSphere(k.b, k.r, o, d));
  return best;
}

inline double HitDisc(const Eigen::Vector3d& c, const Eigen::Vector3d& n, double r,
                      const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const double nd = n.dot(d);
  if (std::abs(nd) < 1e-12) return kNoHit;
  const double t = n.dot(c - o) / nd;
  return t > 1e-9 && (o + t * d - c).norm() <= r ? t : kNoHit;
}

inline double HitCylinder(const Cylinder& k, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const Eigen::Vector3d ab = k.b - k.a;
  const double len = ab.norm();
  const Eigen::Vector3d u = ab / len;
  const Eigen::Vector3d ao = o - k.a;
  const Eigen::Vector3d dp = d - d.dot(u) * u, op = ao - ao.dot(u) * u;
  const double A = dp.squaredNorm(), B = 2 * dp.dot(op), C = op.squaredNorm() - k.r * k.r;
  double best = kNoHit;
  if (A > 1e-12) {
    const double disc = B * B - 4 * A * C;
    if (disc >= 0) {
      const double t = (-B - std::sqrt(disc)) / (2 * A);
      const double s = (ao + t * d).dot(u);
      if (t > 1e-9 && s >= 0 && s <= len) best = t;
    }
  }
  best = std::min(best, HitDisc(k.a, u, k.r, o, d));
  return std::min(best, HitDisc(k.b, u, k.r, o, d));
}

inline double HitBox(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const Eigen::Isometry3d X_BW = b.X_WB.inverse();
  const Eigen::Vector3d ob = X_BW * o, db = X_BW.linear() * d;
  double t0 = -kNoHit, t1 = kNoHit;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(db[i]) < 1e-12) {
      if (std::abs(ob[i]) > b.half[i]) return kNoHit;
      continue;
    }
    double a = (-b.half[i] - ob[i]) / db[i], c = (b.half[i] - ob[i]) / db[i];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
  }
  if (t0 > t1 || t1 < 1e-9) return kNoHit;
  return t0 > 1e-9 ? t0 : t1;
}

inline double HitPlane(const Plane& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const double nd = p.n.dot(d);
  if (std::abs(nd) < 1e-12) return kNoHit;
  const double t = -(p.n.dot(o) + p.d) / nd;
  return t > 1e-9 ? t : kNoHit;
}

struct Scene {
  std::vector<Object> objects;
  std::vector<Plane> planes;

  double Hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    double best = kNoHit;
    for (const Plane& p : planes) best = std::min(best, HitPlane(p, o, d));
    for (const Object& obj : objects) {
      if (std::isfinite(obj.bound_r) && HitSphere(obj.bound_c, obj.bound_r, o, d) == kNoHit &&
          (o - obj.bound_c).norm() > obj.bound_r)
        continue;
      for (const Sphere& s : obj.spheres) best = std::min(best, HitSphere(s.c, s.r, o, d));
      for (const Capsule& k : obj.capsules) best = std::min(best, HitCapsule(k, o, d));
      for (const Box& b : obj.boxes) best = std::min(best, HitBox(b, o, d));
      for (const Cylinder& c : obj.cylinders) best = std::min(best, HitCylinder(c, o, d));
    }
    return best;
  }
};

/// A camera in the world looking along `forward_W` (horizontal), tilted down by `pitch_deg`.
inline Eigen::Isometry3d CameraPose(const Eigen::Vector3d& position_W, double yaw_deg,
                                    double pitch_deg) {
  const double yaw = yaw_deg * M_PI / 180, pitch = pitch_deg * M_PI / 180;
  const Eigen::Vector3d f(std::cos(yaw) * std::cos(pitch), std::sin(yaw) * std::cos(pitch),
                          -std::sin(pitch));
  const Eigen::Vector3d x(std::sin(yaw), -std::cos(yaw), 0);  // right of the view
  const Eigen::Vector3d y = f.cross(x);                        // down in the image
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear().col(0) = x;
  X_WC.linear().col(1) = y;
  X_WC.linear().col(2) = f;
  X_WC.translation() = position_W;
  return X_WC;
}

/// A smooth random field of unit variance: normal values on a grid of `cell_px` pixels,
/// interpolated bilinearly and renormalised.
class SmoothField {
 public:
  SmoothField(int width, int height, int cell_px, Rng& rng)
      : cell_(cell_px), cols_(width / cell_px + 2), rows_(height / cell_px + 2) {
    for (int i = 0; i < cols_ * rows_; ++i) nodes_.push_back(rng.Normal());
  }
  double At(int u, int v) const {
    const double x = double(u) / cell_, y = double(v) / cell_;
    const int i = int(x), j = int(y);
    const double a = x - i, b = y - j;
    const double w[4] = {(1 - a) * (1 - b), a * (1 - b), (1 - a) * b, a * b};
    const double n[4] = {Node(i, j), Node(i + 1, j), Node(i, j + 1), Node(i + 1, j + 1)};
    double sum = 0, norm = 0;
    for (int k = 0; k < 4; ++k) sum += w[k] * n[k], norm += w[k] * w[k];
    return sum / std::sqrt(norm);
  }

 private:
  double Node(int i, int j) const { return nodes_[j * cols_ + i]; }
  int cell_, cols_, rows_;
  std::vector<double> nodes_;
};

/// How the depth camera errs, after the bench's Kinect v1 model (render/depth_sensor.h).
struct Noise {
  double scale = 1.0;            ///< × Nguyen et al. 2012: σ_z = 0.0012 + 0.0019 (z − 0.4)² m.
  double correlated_share = 0.8; ///< Of σ_z², a smooth field of 32-px cells; the rest white.
  bool quantisation = true;      ///< Disparity in 1/8 px: b = 0.075 m, f from the intrinsics.
};

/// The organised cloud the camera sees, in its optical frame, to `max_range_m`.
inline pcl::PointCloud<pcl::PointXYZ> Render(const Scene& scene, const render::Intrinsics& k,
                                             const Eigen::Isometry3d& X_WC, const Noise& noise,
                                             uint64_t seed, double max_range_m = 8.0) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.width = k.width;
  cloud.height = k.height;
  cloud.is_dense = false;
  cloud.points.resize(static_cast<size_t>(k.width) * k.height);
  Rng rng(seed);
  const SmoothField field(k.width, k.height, 32, rng);
  const double a = std::sqrt(noise.correlated_share), b = std::sqrt(1 - noise.correlated_share);
  const double bf = 0.075 * k.fx;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Eigen::Vector3d o = X_WC.translation();
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d ray_C = k.Unproject(u, v, 1.0);  // z = 1
      const Eigen::Vector3d d = (X_WC.linear() * ray_C).normalized();
      const double t = scene.Hit(o, d);
      auto& p = cloud.points[static_cast<size_t>(v) * k.width + u];
      double z = t / ray_C.norm();  // planar depth
      if (!std::isfinite(t) || z > max_range_m) {
        p = pcl::PointXYZ(nan, nan, nan);
        continue;
      }
      const double sigma = noise.scale * (0.0012 + 0.0019 * (z - 0.4) * (z - 0.4));
      z += sigma * (a * field.At(u, v) + b * rng.Normal());
      if (noise.quantisation) z = bf / (std::round(bf / z * 8) / 8);
      const Eigen::Vector3d q = ray_C * z;
      p = pcl::PointXYZ(static_cast<float>(q.x()), static_cast<float>(q.y()),
                        static_cast<float>(q.z()));
    }
  }
  return cloud;
}

/// Render with Nguyen's noise times `noise_scale` (correlated and quantised as the bench's).
inline pcl::PointCloud<pcl::PointXYZ> Render(const Scene& scene, const render::Intrinsics& k,
                                             const Eigen::Isometry3d& X_WC, double noise_scale,
                                             uint64_t seed, double max_range_m = 8.0) {
  Noise noise;
  noise.scale = noise_scale;
  return Render(scene, k, X_WC, noise, seed, max_range_m);
}

/// A person: where they stand, which way they face, how far and which way the upper body leans
/// (legs stay vertical; the torso, arms, neck and head turn about the hip).
struct BodyPose {
  Eigen::Vector2d floor_W{0, 0};
  double yaw_deg = 0;       ///< Facing direction in the world.
  double lean_deg = 0;      ///< Upper body from the vertical.
  double lean_dir_deg = 90; ///< Direction of the lean relative to the facing (90: to the left side).
  double scale = 1.0;       ///< 1: 1.75 m tall.
};

/// The body, its head centre and its upper-body axis (world).
struct Body {
  Object object;
  Eigen::Vector3d head_W;
  Eigen::Vector3d axis_W;
};

inline Body MakeBody(const BodyPose& pose) {
  const double s = pose.scale;
  const double yaw = pose.yaw_deg * M_PI / 180;
  const Eigen::Vector3d facing(std::cos(yaw), std::sin(yaw), 0), side(-std::sin(yaw), std::cos(yaw), 0);
  const double dir = yaw + pose.lean_dir_deg * M_PI / 180, lean = pose.lean_deg * M_PI / 180;
  const Eigen::Vector3d lean_h(std::cos(dir), std::sin(dir), 0);
  const Eigen::Vector3d up = std::cos(lean) * Eigen::Vector3d::UnitZ() + std::sin(lean) * lean_h;
  // The body's lateral axis turned with the lean (perpendicular to `up`).
  const Eigen::Vector3d lateral = (side - side.dot(up) * up).normalized();
  const Eigen::Vector3d base(pose.floor_W.x(), pose.floor_W.y(), 0);
  const Eigen::Vector3d hip = base + Eigen::Vector3d(0, 0, 0.9 * s);
  Body b;
  Object& o = b.object;
  for (double side_m : {-0.1, 0.1}) {  // legs
    o.capsules.push_back({base + side * side_m * s + Eigen::Vector3d(0, 0, 0.1 * s),
                          hip + side * side_m * s - Eigen::Vector3d(0, 0, 0.05 * s), 0.075 * s});
  }
  o.capsules.push_back({hip + up * 0.05 * s, hip + up * 0.42 * s, 0.13 * s});  // torso
  const Eigen::Vector3d shoulder = hip + up * 0.5 * s;
  o.capsules.push_back({shoulder - lateral * 0.17 * s, shoulder + lateral * 0.17 * s, 0.07 * s});
  for (double side_m : {-0.21, 0.21}) {  // arms along the torso
    o.capsules.push_back({shoulder + lateral * side_m * s,
                          hip + up * 0.02 * s + lateral * (side_m + 0.02) * s, 0.045 * s});
  }
  o.capsules.push_back({shoulder, hip + up * 0.62 * s, 0.055 * s});  // neck
  b.head_W = hip + up * 0.74 * s;
  o.spheres.push_back({b.head_W, 0.105 * s});
  o.bound_c = base + Eigen::Vector3d(0, 0, 0.9 * s);
  o.bound_r = 1.1 * s;
  b.axis_W = up;
  (void)facing;
  return b;
}

inline render::Intrinsics Kinect() { return render::Intrinsics::FromFovy(45.6, 640, 480); }

}  // namespace crowdbench::perception::head_detector::synthetic

#include "apps/export_labels.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "common/error.h"
#include "common/format.h"

namespace crowdbench::apps {
namespace {
using nlohmann::ordered_json;

ordered_json BoxJson(const sim::BoxPx& b) { return {b.x0, b.y0, b.x1, b.y1}; }
sim::BoxPx BoxFromJson(const nlohmann::json& j) {
  return {j.at(0).get<int>(), j.at(1).get<int>(), j.at(2).get<int>(), j.at(3).get<int>()};
}
ordered_json VecJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d VecFromJson(const nlohmann::json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}
ordered_json PoseJson(const sim::FloorPose& p) { return {p.p_m.x(), p.p_m.y(), p.theta_rad}; }
sim::FloorPose PoseFromJson(const nlohmann::json& j) {
  return {{j.at(0).get<double>(), j.at(1).get<double>()}, j.at(2).get<double>()};
}

/// KITTI's occlusion state from the visible share: 0 fully visible, 1 partly, 2 largely
/// occluded, 3 unknown.
int KittiOccluded(double visibility) {
  if (visibility < 0) return 3;
  return visibility >= 0.8 ? 0 : visibility >= 0.4 ? 1 : 2;
}

}  // namespace

const std::vector<std::string>& SeedClasses() {
  static const std::vector<std::string> classes = {"person", "crutches", "walking_frame",
                                                   "wheelchair", "push_wheelchair"};
  return classes;
}

Rle EncodeRle(const cv::Mat& mask) {
  CB_CHECK(mask.type() == CV_8U, "EncodeRle: expected an 8-bit mask");
  Rle rle{mask.rows, mask.cols, {}};
  bool inside = false;
  int run = 0;
  for (int c = 0; c < mask.cols; ++c)
    for (int r = 0; r < mask.rows; ++r) {
      const bool m = mask.at<uint8_t>(r, c) != 0;
      if (m != inside) {
        rle.counts.push_back(run);
        run = 0;
        inside = m;
      }
      ++run;
    }
  rle.counts.push_back(run);
  return rle;
}

cv::Mat DecodeRle(const Rle& rle) {
  cv::Mat mask(rle.height, rle.width, CV_8U, cv::Scalar(0));
  long at = 0;
  const long total = static_cast<long>(rle.height) * rle.width;
  for (size_t i = 0; i < rle.counts.size(); ++i) {
    CB_CHECK(rle.counts[i] >= 0 && at + rle.counts[i] <= total, "RLE runs exceed the image");
    if (i % 2 == 1)
      for (long p = at; p < at + rle.counts[i]; ++p) mask.at<uint8_t>(p % rle.height, p / rle.height) = 1;
    at += rle.counts[i];
  }
  CB_CHECK(at == total, "RLE runs cover " << at << " of " << total << " pixels");
  return mask;
}

SampleLabels LabelSample(const sim::TruthFrame& truth, const cv::Mat& agent_index,
                         const render::Intrinsics& k, const Eigen::Isometry3d& X_WC,
                         const std::string& stem) {
  SampleLabels s;
  s.frame = truth.index;
  s.t_s = truth.t_s;
  s.stem = stem;
  s.width_px = agent_index.cols;
  s.height_px = agent_index.rows;
  s.robot = truth.robot;
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  for (size_t i = 0; i < truth.agents.size(); ++i) {
    const sim::AgentTruth& a = truth.agents[i];
    if (!a.active || a.visible_px <= 0) continue;
    ObjectLabel o;
    o.track_id = a.id;
    o.group_id = a.group_id;
    o.category = a.seed_class;
    o.kind = a.kind;
    o.box = a.box;
    // A silhouette window larger than the offscreen buffer is rendered at 1/2, 1/3, … of the
    // resolution (docs/ground_truth.md), its box then a pixel or two short; the visible pixels are
    // exact and part of the silhouette, so the amodal box holds them.
    o.amodal_box = a.amodal_box;
    if (!o.amodal_box.empty()) {
      o.amodal_box.x0 = std::min(o.amodal_box.x0, a.box.x0);
      o.amodal_box.y0 = std::min(o.amodal_box.y0, a.box.y0);
      o.amodal_box.x1 = std::max(o.amodal_box.x1, a.box.x1);
      o.amodal_box.y1 = std::max(o.amodal_box.y1, a.box.y1);
    }
    o.visible_px = a.visible_px;
    o.silhouette_px = a.silhouette_px;
    o.valid_depth_px = a.valid_depth_px;
    o.visibility = a.visibility;
    o.truncated = a.truncated;
    if (a.silhouette_px > 0) o.truncation = std::max(0.0, 1.0 - double(a.unoccluded_px) / a.silhouette_px);
    o.centroid_C = X_CW * a.centroid_W;
    o.centroid_depth_m = o.centroid_C.z();
    o.visible_centroid_C = X_CW * a.visible_centroid_W;
    for (const sim::PersonTruth& p : a.people) {
      HeadLabel h;
      h.head_C = X_CW * p.head_W;
      h.pose = p.pose;
      if (h.head_C.z() > 0) {
        h.uv_px = k.Project(h.head_C);
        h.in_image = h.uv_px.x() >= -0.5 && h.uv_px.y() >= -0.5 && h.uv_px.x() < k.width - 0.5 &&
                     h.uv_px.y() < k.height - 0.5;
      }
      o.heads.push_back(h);
    }
    cv::Mat mask = agent_index == static_cast<int>(i);
    o.mask = EncodeRle(mask);
    s.objects.push_back(std::move(o));
  }
  return s;
}

ordered_json ToJson(const SampleLabels& s) {
  ordered_json j;
  j["frame"] = s.frame;
  j["t_s"] = s.t_s;
  j["stem"] = s.stem;
  j["size"] = {s.width_px, s.height_px};
  j["robot"] = {{"pose", PoseJson(s.robot.pose_W)}, {"odometry", PoseJson(s.robot.odometry_W)},
                {"speed_mps", s.robot.speed_mps}, {"odometer_m", s.robot.odometer_m}};
  ordered_json objects = ordered_json::array();
  for (const ObjectLabel& o : s.objects) {
    ordered_json heads = ordered_json::array();
    for (const HeadLabel& h : o.heads)
      heads.push_back({{"head_C", VecJson(h.head_C)}, {"uv_px", {h.uv_px.x(), h.uv_px.y()}},
                       {"in_image", h.in_image}, {"pose", h.pose}});
    objects.push_back({{"track_id", o.track_id}, {"group_id", o.group_id},
                       {"category", o.category}, {"kind", o.kind}, {"box", BoxJson(o.box)},
                       {"amodal_box", BoxJson(o.amodal_box)}, {"visible_px", o.visible_px},
                       {"silhouette_px", o.silhouette_px}, {"valid_depth_px", o.valid_depth_px},
                       {"visibility", o.visibility}, {"truncated", o.truncated},
                       {"truncation", o.truncation}, {"centroid_C", VecJson(o.centroid_C)},
                       {"centroid_depth_m", o.centroid_depth_m},
                       {"visible_centroid_C", VecJson(o.visible_centroid_C)}, {"heads", heads},
                       {"rle", {{"size", {o.mask.height, o.mask.width}}, {"counts", o.mask.counts}}}});
  }
  j["objects"] = std::move(objects);
  return j;
}

SampleLabels SampleFromJson(const nlohmann::json& j) {
  SampleLabels s;
  s.frame = j.at("frame");
  s.t_s = j.at("t_s");
  s.stem = j.at("stem");
  s.width_px = j.at("size").at(0);
  s.height_px = j.at("size").at(1);
  const auto& robot = j.at("robot");
  s.robot.pose_W = PoseFromJson(robot.at("pose"));
  s.robot.odometry_W = PoseFromJson(robot.at("odometry"));
  s.robot.speed_mps = robot.at("speed_mps");
  s.robot.odometer_m = robot.at("odometer_m");
  for (const auto& jo : j.at("objects")) {
    ObjectLabel o;
    o.track_id = jo.at("track_id");
    o.group_id = jo.at("group_id");
    o.category = jo.at("category");
    o.kind = jo.at("kind");
    o.box = BoxFromJson(jo.at("box"));
    o.amodal_box = BoxFromJson(jo.at("amodal_box"));
    o.visible_px = jo.at("visible_px");
    o.silhouette_px = jo.at("silhouette_px");
    o.valid_depth_px = jo.at("valid_depth_px");
    o.visibility = jo.at("visibility");
    o.truncated = jo.at("truncated");
    o.truncation = jo.at("truncation");
    o.centroid_C = VecFromJson(jo.at("centroid_C"));
    o.centroid_depth_m = jo.at("centroid_depth_m");
    o.visible_centroid_C = VecFromJson(jo.at("visible_centroid_C"));
    for (const auto& jh : jo.at("heads"))
      o.heads.push_back({VecFromJson(jh.at("head_C")),
                         {jh.at("uv_px").at(0).get<double>(), jh.at("uv_px").at(1).get<double>()},
                         jh.at("in_image").get<bool>(), jh.value("pose", std::string())});
    o.mask.height = jo.at("rle").at("size").at(0);
    o.mask.width = jo.at("rle").at("size").at(1);
    o.mask.counts = jo.at("rle").at("counts").get<std::vector<int>>();
    s.objects.push_back(std::move(o));
  }
  return s;
}

std::string MobilityAidsYaml(const SampleLabels& s, const std::string& filename) {
  std::ostringstream y;
  y << "annotation:\n"
    << "  filename: " << filename << "\n"
    << "  size:\n    width: " << s.width_px << "\n    height: " << s.height_px << "\n    depth: 3\n";
  if (s.objects.empty()) return y.str();
  y << "  object:\n";
  for (const ObjectLabel& o : s.objects)
    y << "  - name: " << o.category << "\n    bndbox:\n"
      << "      xmin: " << o.box.x0 << "\n      ymin: " << o.box.y0 << "\n"
      << "      xmax: " << o.box.x1 << "\n      ymax: " << o.box.y1 << "\n"
      << "      depth: " << Format("%.4f", o.centroid_depth_m) << "\n";
  return y.str();
}

std::string KittiLabels(const SampleLabels& s) {
  std::ostringstream t;
  // 2D labels: the 3D fields carry KITTI's "not given" values (dimensions -1, location -1000,
  // rotation -10), so that KITTI readers parse every line; the 3D truth is in the COCO extras.
  for (const ObjectLabel& o : s.objects)
    t << o.category << ' ' << Format("%.2f", o.truncation) << ' ' << KittiOccluded(o.visibility)
      << " -10 " << Format("%.2f %.2f %.2f %.2f", double(o.box.x0), double(o.box.y0),
                           double(o.box.x1 + 1), double(o.box.y1 + 1))
      << " -1 -1 -1 -1000 -1000 -1000 -10\n";
  return t.str();
}

}  // namespace crowdbench::apps

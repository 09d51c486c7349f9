#include "apps/export_dataset.h"

#include <chrono>
#include <ctime>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "apps/chart.h"
#include "apps/export_labels.h"
#include "apps/pictures.h"
#include "common/error.h"
#include "common/files.h"
#include "common/format.h"
#include "render/depth_sensor.h"

namespace crowdbench::apps {
namespace fs = std::filesystem;
using nlohmann::ordered_json;
namespace {

const char* const kSplits[3] = {"train", "val", "test"};
constexpr std::uintmax_t kMaxLabelsBytes = std::uintmax_t{4} << 30;
constexpr int kDepthBins = 9;  // 0–1, 1–2, …, 7–8 m and beyond 8 m (seed 001, Fig. 5)
const char* const kVisibilityBands[5] = {"unknown", "0-25 %", "25-50 %", "50-75 %", "75-100 %"};
constexpr int kContactSamples = 12;
constexpr int kContactMinPx = 150;  // smaller objects are labelled but not drawn on the sheet

int CategoryId(const std::string& name) {
  const auto& c = SeedClasses();
  const auto it = std::find(c.begin(), c.end(), name);
  CB_CHECK(it != c.end(), "export: class '" << name << "' is not one of seed 001's five");
  return static_cast<int>(it - c.begin()) + 1;
}

int DepthBin(double z_m) { return std::clamp(static_cast<int>(std::floor(z_m)), 0, kDepthBins - 1); }

int VisibilityBand(double v) {
  if (v < 0) return 0;
  return 1 + std::min(3, static_cast<int>(v * 4));
}

/// One COCO file being written: its images and annotations as JSON text.
struct CocoFile {
  std::string images, annotations;
  int image_count = 0;
};

struct Stats {
  std::map<std::string, int> split_sequences, split_samples;
  std::map<std::string, std::vector<std::string>> split_names;  ///< The sequences of each split.
  std::map<std::string, std::map<std::string, int>> split_class;
  std::map<std::string, std::array<int, kDepthBins>> class_depth;
  std::map<std::string, std::array<int, 5>> class_visibility;
};

struct Pick {  // a sample for the contact sheet
  fs::path rgb;
  SampleLabels labels;
};

std::string Rel(const SequenceSpec& s, const std::string& what, const std::string& stem, const char* ext) {
  return "sequences/" + s.name + "/" + s.camera + "/" + what + "/" + stem + ext;
}

ordered_json CocoImage(int id, const SequenceSpec& s, const SampleLabels& l) {
  return {{"id", id},
          {"file_name", Rel(s, "rgb", l.stem, ".png")},
          {"width", l.width_px},
          {"height", l.height_px},
          {"depth_file_name", Rel(s, "depth", l.stem, ".png")},
          {"depthjet_file_name", Rel(s, "depthjet", l.stem, ".png")},
          {"invalid_file_name", Rel(s, "invalid", l.stem, ".png")},
          {"instance_file_name", Rel(s, "instance", l.stem, ".png")},
          {"sequence", s.name},
          {"camera", s.camera},
          {"frame", l.frame},
          {"t_s", l.t_s},
          {"odometry", {l.robot.odometry_W.p_m.x(), l.robot.odometry_W.p_m.y(), l.robot.odometry_W.theta_rad}}};
}

ordered_json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

ordered_json CocoAnnotation(int id, int image_id, const ObjectLabel& o) {
  ordered_json heads = ordered_json::array();
  for (const HeadLabel& h : o.heads)
    heads.push_back({{"head_C", Vec(h.head_C)}, {"uv_px", {h.uv_px.x(), h.uv_px.y()}}, {"in_image", h.in_image},
                     {"pose", h.pose}});
  const sim::BoxPx& b = o.box;
  const sim::BoxPx& a = o.amodal_box;
  return {{"id", id},
          {"image_id", image_id},
          {"category_id", CategoryId(o.category)},
          {"bbox", {b.x0, b.y0, b.x1 - b.x0 + 1, b.y1 - b.y0 + 1}},
          {"area", o.visible_px},
          {"iscrowd", 0},
          {"segmentation", {{"size", {o.mask.height, o.mask.width}}, {"counts", o.mask.counts}}},
          {"amodal_bbox", a.empty() ? ordered_json(nullptr)
                                    : ordered_json{a.x0, a.y0, a.x1 - a.x0 + 1, a.y1 - a.y0 + 1}},
          {"visibility", o.visibility},
          {"truncated", o.truncated},
          {"truncation", o.truncation},
          {"centroid_C", Vec(o.centroid_C)},
          {"centroid_depth_m", o.centroid_depth_m},
          {"visible_centroid_C", Vec(o.visible_centroid_C)},
          {"valid_depth_px", o.valid_depth_px},
          {"track_id", o.track_id},
          {"group_id", o.group_id},
          {"kind", o.kind},
          {"heads", heads}};
}

void AppendJson(std::string* list, const ordered_json& j) {
  if (!list->empty()) *list += ",\n";
  *list += j.dump();
}

std::string CocoText(const CocoFile& f, const std::string& description) {
  ordered_json categories = ordered_json::array();
  for (size_t i = 0; i < SeedClasses().size(); ++i)
    categories.push_back({{"id", i + 1}, {"name", SeedClasses()[i]}, {"supercategory", "person"}});
  ordered_json info = {{"description", description}, {"version", CROWDBENCH_VERSION}};
  return "{\"info\": " + info.dump() + ",\n\"categories\": " + categories.dump() +
         ",\n\"images\": [\n" + f.images + "\n],\n\"annotations\": [\n" + f.annotations + "\n]}\n";
}

ordered_json SequenceEntry(const SequenceSpec& s, const nlohmann::json& labels) {
  ordered_json e;
  e["name"] = s.name;
  e["camera"] = s.camera;
  e["split"] = s.split;
  e["folder"] = "sequences/" + s.name + "/" + s.camera;
  e["scenario"] = labels.at("scenario");
  e["source"] = s.source;
  e["seed"] = s.seed;
  e["frames_rendered"] = s.frames;
  e["every"] = s.every;
  e["samples"] = labels.at("samples").size();
  e["frame_rate_hz"] = labels.at("frame_rate_hz");
  e["sensor"] = labels.at("sensor");
  e["sensor_config"] = labels.at("sensor_config");
  e["intrinsics"] = labels.at("intrinsics");
  e["X_BC"] = labels.at("X_BC");
  for (const char* key : {"randomised", "sensor_height_m", "sensor_pitch_deg", "look"}) e[key] = labels.at(key);
  e["scenario_yaml"] = s.yaml;
  return e;
}

// ---- The card -----------------------------------------------------------------------------------

const cv::Scalar kClassColour[5] = {{60, 180, 75}, {48, 130, 245}, {180, 30, 145}, {230, 50, 50}, {25, 225, 255}};

cv::Mat DepthBinsPlot(const Stats& st) {
  cv::Mat img(420, 820, CV_8UC3, cv::Scalar(255, 255, 255));
  int top = 1;
  for (const auto& [c, bins] : st.class_depth)
    for (int n : bins) top = std::max(top, n);
  const Chart chart{&img, {70, 40, 520, 320}, 0, kDepthBins, 0, top * 1.1};
  double step = std::max(1.0, std::pow(10.0, std::floor(std::log10(top * 1.1))));
  if (top * 1.1 / step < 4) step /= 2;
  chart.Axes("instances per centroid depth (seed 001, Fig. 5)", "centroid depth (m)", "instances", 1,
             std::max(1.0, step));
  const double w = 1.0 / (SeedClasses().size() + 1);
  for (size_t k = 0; k < SeedClasses().size(); ++k) {
    const auto it = st.class_depth.find(SeedClasses()[k]);
    if (it != st.class_depth.end())
      for (int b = 0; b < kDepthBins; ++b) {
        const double x = b + w * (k + 0.5);
        cv::rectangle(img, chart.P(x, 0), chart.P(x + w, it->second[b]), kClassColour[k], cv::FILLED);
      }
    Chart::LegendEntry(&img, {610, 60 + 24 * static_cast<int>(k)}, kClassColour[k], SeedClasses()[k], true);
  }
  cv::putText(img, "last bin: 8 m and beyond", {70, 405}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {80, 80, 80}, 1, cv::LINE_AA);
  return img;
}

cv::Mat ContactSheet(const std::vector<Pick>& picks) {
  const int tile_w = 320, cols = 4;
  std::vector<cv::Mat> tiles;
  for (const Pick& p : picks) {
    cv::Mat rgb = cv::imread(p.rgb.string(), cv::IMREAD_COLOR);
    CB_CHECK(!rgb.empty(), "cannot read " << p.rgb.string());
    for (const ObjectLabel& o : p.labels.objects) {
      if (o.visible_px < kContactMinPx) continue;
      const cv::Scalar colour = kClassColour[CategoryId(o.category) - 1];
      cv::rectangle(rgb, {o.box.x0, o.box.y0}, {o.box.x1, o.box.y1}, colour, 2);
      cv::putText(rgb, Format("%s %.1fm", o.category.c_str(), o.centroid_depth_m), {o.box.x0, std::max(12, o.box.y0 - 4)},
                  cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv::LINE_AA);
    }
    cv::Mat tile;
    cv::resize(rgb, tile, {tile_w, tile_w * rgb.rows / rgb.cols}, 0, 0, cv::INTER_AREA);
    tiles.push_back(tile);
  }
  if (tiles.empty()) return cv::Mat(40, tile_w, CV_8UC3, cv::Scalar(255, 255, 255));
  const int tile_h = tiles[0].rows;
  const int rows = (static_cast<int>(tiles.size()) + cols - 1) / cols;
  cv::Mat sheet(rows * tile_h, cols * tile_w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < tiles.size(); ++i) {
    cv::Mat t = tiles[i];
    if (t.rows != tile_h) cv::resize(t, t, {tile_w, tile_h});
    t.copyTo(sheet(cv::Rect(static_cast<int>(i % cols) * tile_w, static_cast<int>(i / cols) * tile_h, tile_w, tile_h)));
  }
  return sheet;
}

std::string Today() {
  const std::time_t now = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  return buf;
}

std::string CardText(const Stats& st, const ExportOptions& o, const ExportSummary& s) {
  std::ostringstream md;
  md << "# CrowdBench synthetic dataset\n\n"
     << "Written " << Today() << " by crowdbench " << CROWDBENCH_VERSION << " with:\n\n    "
     << o.command << "\n\n"
     << s.samples << " samples in " << s.sequences << " sequences. Labels are exact (the simulator's "
     << "ground truth): visible and amodal boxes, masks, visibility, centroid (3D, camera frame) and "
     << "centroid depth, track and group ids, heads. Layout and fields: docs/export.md.\n\n";
  md << "## Per split\n\n| split | sequences | samples |";
  for (const std::string& c : SeedClasses()) md << " " << c << " |";
  md << "\n|---|---:|---:|";
  for (size_t i = 0; i < SeedClasses().size(); ++i) md << "---:|";
  md << "\n";
  for (const char* split : kSplits) {
    md << "| " << split << " | " << (st.split_sequences.count(split) ? st.split_sequences.at(split) : 0)
       << " | " << (st.split_samples.count(split) ? st.split_samples.at(split) : 0) << " |";
    for (const std::string& c : SeedClasses()) {
      int n = 0;
      if (st.split_class.count(split) && st.split_class.at(split).count(c)) n = st.split_class.at(split).at(c);
      md << " " << n << " |";
    }
    md << "\n";
  }
  md << "\nSplits are by scenario and seed: every frame of a sequence is in one split.\n\n";
  for (const char* split : kSplits) {
    md << "- " << split << ":";
    if (st.split_names.count(split))
      for (const std::string& n : st.split_names.at(split)) md << " " << n;
    md << "\n";
  }
  md << "\n";
  md << "## Per centroid depth (instances)\n\n| class |";
  for (int b = 0; b < kDepthBins; ++b) md << (b + 1 < kDepthBins ? Format(" %d-%d m |", b, b + 1) : " > 8 m |");
  md << "\n|---|";
  for (int b = 0; b < kDepthBins; ++b) md << "---:|";
  md << "\n";
  for (const std::string& c : SeedClasses()) {
    md << "| " << c << " |";
    const auto it = st.class_depth.find(c);
    for (int b = 0; b < kDepthBins; ++b) md << " " << (it == st.class_depth.end() ? 0 : it->second[b]) << " |";
    md << "\n";
  }
  md << "\n![Instances per centroid depth](card/depth_bins.png)\n\n";
  md << "## Per visibility (visible share of the silhouette)\n\n| class |";
  for (const char* v : kVisibilityBands) md << " " << v << " |";
  md << "\n|---|---:|---:|---:|---:|---:|\n";
  for (const std::string& c : SeedClasses()) {
    md << "| " << c << " |";
    const auto it = st.class_visibility.find(c);
    for (int b = 0; b < 5; ++b) md << " " << (it == st.class_visibility.end() ? 0 : it->second[b]) << " |";
    md << "\n";
  }
  md << "\n## Samples\n\n![Samples with their labels](card/contact_sheet.png)\n\n"
     << "Twelve samples spread over the dataset; boxes drawn for objects of at least " << kContactMinPx
     << " visible pixels, with their class and centroid depth.\n";
  if (!s.warnings.empty()) {
    md << "\n## Warnings\n\n";
    for (const std::string& w : s.warnings) md << "- " << w << "\n";
  }
  md << "\n## Not in this dataset\n\n"
     << "- Randomised sensor noise parameters: no published spread across Kinect units was found; "
        "the noise is each model's as the scenario sets it. With `randomise` (or `--randomise`) the "
        "sensor's height and pitch, the lights and the floor and wall surfaces are drawn per seed "
        "(dataset.json gives each sequence's draws); clothing, statures and speeds always are.\n"
     << "- KITTI labels carry 2D boxes only (their 3D fields hold KITTI's \"not given\" values); the "
        "3D truth is in the COCO extras.\n";
  return md.str();
}

}  // namespace

void WriteDataset(const std::vector<SequenceSpec>& plan, const ExportOptions& o, const fs::path& root,
                  ExportSummary* summary) {
  std::map<std::string, CocoFile> coco;  // "<camera>_<split>"
  Stats st;
  ordered_json sequences = ordered_json::array();
  int image_id = 0, annotation_id = 0, total = 0;
  for (const SequenceSpec& s : plan) total += s.samples();
  std::vector<int> pick_at;
  for (int i = 0; i < kContactSamples && total > 0; ++i) pick_at.push_back(i * total / kContactSamples);
  std::vector<Pick> picks;
  int sample_index = 0;
  std::set<std::string> counted_units;
  for (const SequenceSpec& s : plan) {
    const fs::path dir = root / "sequences" / s.name / s.camera;
    const nlohmann::json labels = nlohmann::json::parse(ReadFile(dir / "labels.json", kMaxLabelsBytes));
    sequences.push_back(SequenceEntry(s, labels));
    if (counted_units.insert(s.name).second) {
      ++st.split_sequences[s.split];
      st.split_names[s.split].push_back(s.name);
    }
    CocoFile& file = coco[s.camera + "_" + s.split];
    for (const auto& js : labels.at("samples")) {
      const SampleLabels l = SampleFromJson(js);
      ++st.split_samples[s.split];
      const int id = ++image_id;
      AppendJson(&file.images, CocoImage(id, s, l));
      ++file.image_count;
      for (const ObjectLabel& ob : l.objects) {
        AppendJson(&file.annotations, CocoAnnotation(++annotation_id, id, ob));
        ++st.split_class[s.split][ob.category];
        st.class_depth[ob.category][DepthBin(ob.centroid_depth_m)] += 1;
        st.class_visibility[ob.category][VisibilityBand(ob.visibility)] += 1;
      }
      if (std::find(pick_at.begin(), pick_at.end(), sample_index) != pick_at.end())
        picks.push_back({dir / "rgb" / (l.stem + ".png"), l});
      ++sample_index;
    }
  }
  if (o.formats.coco) {
    fs::create_directories(root / "coco");
    std::set<std::string> cameras;
    for (const SequenceSpec& s : plan) cameras.insert(s.camera);
    for (const std::string& camera : cameras)
      for (const char* split : kSplits) {
        const std::string key = camera + "_" + split;
        WriteFileAtomic(root / "coco" / (key + ".json"),
                        CocoText(coco[key], Format("CrowdBench %s, %s camera", split, camera.c_str())));
      }
  }
  for (const char* split : kSplits)
    if (!st.split_sequences.count(split))
      summary->warnings.push_back(Format("the %s split has no sequence (%d sequences in all; give more seeds or other shares)",
                                         split, static_cast<int>(counted_units.size())));
  for (const std::string& c : SeedClasses())
    if (!st.class_depth.count(c)) summary->warnings.push_back("no instance of class " + c);

  ordered_json ds;
  ds["format"] = "crowdbench-dataset";
  ds["format_version"] = 1;
  ds["written_by"] = std::string("crowdbench ") + CROWDBENCH_VERSION;
  ordered_json categories = ordered_json::array();
  for (size_t i = 0; i < SeedClasses().size(); ++i) categories.push_back({{"id", i + 1}, {"name", SeedClasses()[i]}});
  ds["categories"] = categories;
  ordered_json reasons = ordered_json::array();
  for (int r = 0; r < render::kInvalidReasonCount; ++r)
    reasons.push_back(render::InvalidReasonName(static_cast<render::InvalidReason>(r)));
  ds["images"] = {{"rgb", "8-bit colour PNG"},
                  {"depth", "16-bit PNG, planar depth in millimetres, 0 = invalid"},
                  {"depthjet", "8-bit colour PNG: seed 001's DepthJet of the depth image"},
                  {"invalid", "8-bit PNG: the invalid-pixel reason, 0 = valid"},
                  {"instance", "16-bit PNG: the agent id (track_id) per pixel, 0 = none"},
                  {"invalid_reasons", reasons}};
  ds["formats"] = {{"coco", o.formats.coco}, {"mobility_aids", o.formats.mobility_aids},
                   {"kitti", o.formats.kitti}, {"pcd", o.formats.pcd}};
  ds["split_shares"] = o.split;
  ds["sequences"] = sequences;
  WriteFileAtomic(root / "dataset.json", ds.dump(1) + "\n");

  summary->split_sequences = st.split_sequences;
  summary->split_samples = st.split_samples;
  summary->split_class_objects = st.split_class;
  fs::create_directories(root / "card");
  WritePng(root / "card" / "depth_bins.png", DepthBinsPlot(st));
  WritePng(root / "card" / "contact_sheet.png", ContactSheet(picks));
  WriteFileAtomic(root / "CARD.md", CardText(st, o, *summary));
}

}  // namespace crowdbench::apps

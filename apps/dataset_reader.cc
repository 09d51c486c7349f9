#include "apps/dataset_reader.h"

#include <map>
#include <set>
#include <nlohmann/json.hpp>

#include "apps/export_labels.h"
#include "common/error.h"
#include "common/files.h"

namespace crowdbench::apps {
namespace fs = std::filesystem;

namespace {

/// Largest COCO file read: the 3600-sample export with masks holds about 150 MB per split.
constexpr std::uintmax_t kMaxCocoBytes = std::uintmax_t{4} << 30;

nlohmann::json ReadJson(const fs::path& path, std::uintmax_t max_bytes) {
  nlohmann::json j = nlohmann::json::parse(ReadFile(path, max_bytes), nullptr, false);
  CB_CHECK(!j.is_discarded(), path.string() << ": not valid JSON");
  return j;
}

void CheckCategories(const nlohmann::json& categories, const fs::path& file) {
  std::vector<std::string> names;
  if (categories.is_array())
    for (const auto& c : categories) names.push_back(c.value("name", ""));
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  CB_CHECK(names == SeedClasses(), file.string() << ": its categories are [" << list
                                                 << "], not seed 001's five classes (person, crutches, "
                                                    "walking_frame, wheelchair, push_wheelchair)");
}

// The manifest of a dataset of the export, with seed 001's classes.
nlohmann::json CheckIsDataset(const fs::path& dir) {
  std::error_code ec;
  const fs::path manifest = dir / "dataset.json";
  CB_CHECK(fs::is_regular_file(manifest, ec),
           dir.string() << ": not a crowdbench dataset (no dataset.json; make one with crowdbench export)");
  nlohmann::json j = ReadJson(manifest, kMaxScenarioBytes * 8);
  CheckCategories(j.value("categories", nlohmann::json()), manifest);
  return j;
}

struct SequenceCamera {
  render::Intrinsics k;
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
};

// Per sequence name, its camera's intrinsics and extrinsic (dataset.json).
std::map<std::string, SequenceCamera> SequenceCameras(const nlohmann::json& manifest, const std::string& camera,
                                                     const fs::path& file) {
  std::map<std::string, SequenceCamera> out;
  try {
    for (const auto& s : manifest.at("sequences")) {
      if (s.at("camera").get<std::string>() != camera) continue;
      SequenceCamera c;
      const auto& k = s.at("intrinsics");
      c.k.fx = k.at("fx"), c.k.fy = k.at("fy"), c.k.cx = k.at("cx"), c.k.cy = k.at("cy");
      c.k.width = k.at("width_px"), c.k.height = k.at("height_px");
      for (int r = 0; r < 4; ++r)
        for (int col = 0; col < 4; ++col) c.X_BC.matrix()(r, col) = s.at("X_BC").at(r).at(col).get<double>();
      out[s.at("name").get<std::string>()] = c;
    }
  } catch (const nlohmann::json::exception& e) {
    CB_FAIL(file.string() << ": its sequences are not the export's layout (" << e.what() << ")");
  }
  return out;
}

}  // namespace

std::vector<std::string> DatasetCameras(const fs::path& dir) {
  CheckIsDataset(dir);
  std::set<std::string> cameras;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir / "coco", ec)) {
    const std::string name = e.path().stem().string();
    const size_t cut = name.rfind('_');
    if (e.path().extension() == ".json" && cut != std::string::npos) cameras.insert(name.substr(0, cut));
  }
  return {cameras.begin(), cameras.end()};
}

std::vector<DatasetImage> ReadDatasetSplit(const fs::path& dir, const std::string& camera, const std::string& split) {
  const std::map<std::string, SequenceCamera> cameras = SequenceCameras(CheckIsDataset(dir), camera, dir / "dataset.json");
  std::error_code ec;
  const fs::path coco = dir / "coco" / (camera + "_" + split + ".json");
  CB_CHECK(fs::is_regular_file(coco, ec), dir.string() << ": no " << split << " split for camera " << camera
                                                       << " (no coco/" << coco.filename().string() << ")");
  const nlohmann::json j = ReadJson(coco, kMaxCocoBytes);
  CheckCategories(j.value("categories", nlohmann::json()), coco);
  try {
    std::vector<DatasetImage> images;
    std::map<int, size_t> index_of_id;
    for (const auto& im : j.at("images")) {
      DatasetImage d;
      d.id = im.at("id").get<int>();
      d.rgb = dir / im.at("file_name").get<std::string>();
      d.depthjet = dir / im.at("depthjet_file_name").get<std::string>();
      d.depth = dir / im.at("depth_file_name").get<std::string>();
      d.width_px = im.at("width").get<int>();
      d.height_px = im.at("height").get<int>();
      d.sequence = im.at("sequence").get<std::string>();
      d.frame = im.at("frame").get<int>();
      const auto cam = cameras.find(d.sequence);
      CB_CHECK(cam != cameras.end(), coco.string() << ": image " << d.id << " is of sequence " << d.sequence
                                                   << ", which dataset.json does not list for camera " << camera);
      d.intrinsics = cam->second.k;
      d.X_FC = cam->second.X_BC;
      CB_CHECK(index_of_id.emplace(d.id, images.size()).second, coco.string() << ": image id " << d.id << " twice");
      images.push_back(std::move(d));
    }
    for (const auto& a : j.at("annotations")) {
      const int image_id = a.at("image_id").get<int>();
      auto it = index_of_id.find(image_id);
      CB_CHECK(it != index_of_id.end(), coco.string() << ": annotation " << a.value("id", -1) << " names image "
                                                      << image_id << ", which is not listed");
      DatasetObject o;
      o.category = a.at("category_id").get<int>();
      CB_CHECK(o.category >= 1 && o.category <= 5, coco.string() << ": category_id " << o.category);
      const auto& b = a.at("bbox");
      o.box = {b.at(0).get<int>(), b.at(1).get<int>(), b.at(0).get<int>() + b.at(2).get<int>() - 1,
               b.at(1).get<int>() + b.at(3).get<int>() - 1};
      o.centroid_depth_m = a.at("centroid_depth_m").get<double>();
      o.visibility = a.at("visibility").get<double>();
      o.area_px = a.at("area").get<int>();
      o.valid_depth_px = a.at("valid_depth_px").get<int>();
      o.track_id = a.at("track_id").get<int>();
      for (const auto& h : a.value("heads", nlohmann::json::array())) {
        const auto& c = h.at("head_C");
        o.heads.push_back({{c.at(0).get<double>(), c.at(1).get<double>(), c.at(2).get<double>()},
                           h.at("in_image").get<bool>(), h.value("pose", std::string())});
      }
      images[it->second].objects.push_back(o);
    }
    return images;
  } catch (const nlohmann::json::exception& e) {
    CB_FAIL(coco.string() << ": not the export's COCO layout (" << e.what() << ")");
  }
}

}  // namespace crowdbench::apps

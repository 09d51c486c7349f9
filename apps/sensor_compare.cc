#include "apps/sensor_compare.h"

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "apps/depth_stats.h"
#include "apps/pictures.h"
#include "apps/scenario.h"
#include "common/error.h"
#include "common/files.h"
#include "common/format.h"
#include "common/interrupt.h"
#include "common/stats.h"
#include "render/frame_source.h"

namespace crowdbench::apps {
namespace {

namespace fs = std::filesystem;

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

void CheckSize(const fs::path& path, int width, int height) {
  CB_CHECK(width > 0 && height > 0 && width <= kMaxFrameSide_px && height <= kMaxFrameSide_px,
           path.string() << ": a " << width << " x " << height << " frame (at most "
                         << kMaxFrameSide_px << " px a side)");
}

// A PNG's size from its IHDR chunk, read before the image is decoded (a small file can claim a
// huge image).
void CheckPngHeader(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char h[24] = {};
  in.read(reinterpret_cast<char*>(h), sizeof h);
  const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  CB_CHECK(in.gcount() == 24 && std::equal(signature, signature + 8, h),
           path.string() << ": not a PNG file");
  auto be32 = [&](int at) {
    return static_cast<int64_t>(h[at]) << 24 | h[at + 1] << 16 | h[at + 2] << 8 | h[at + 3];
  };
  const int64_t w = be32(16), hh = be32(20);
  CheckSize(path, static_cast<int>(std::min<int64_t>(w, kMaxFrameSide_px + 1)),
            static_cast<int>(std::min<int64_t>(hh, kMaxFrameSide_px + 1)));
}

RecordedFrame ReadDepthPng(const fs::path& path) {
  CheckPngHeader(path);
  const cv::Mat raw = cv::imread(path.string(), cv::IMREAD_ANYDEPTH);
  CB_CHECK(!raw.empty(), path.string() << ": cannot be decoded as a PNG");
  CB_CHECK(raw.type() == CV_16U, path.string()
                                     << ": not a 16-bit depth image (a depth PNG holds millimetres "
                                        "in 16 bits, 0 = invalid)");
  RecordedFrame f;
  raw.convertTo(f.depth_m, CV_32F, 1e-3);
  return f;
}

// The focal length an organised cloud's own points give: u − c_x = f x / z, as a median over
// the points at least 40 px off the centre column.
std::optional<double> CloudFocal(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  const double cx = 0.5 * (cloud.width - 1.0);
  std::vector<double> f;
  for (uint32_t v = 0; v < cloud.height; v += 4)
    for (uint32_t u = 0; u < cloud.width; u += 4) {
      const pcl::PointXYZ& p = cloud.at(u, v);
      if (!std::isfinite(p.z) || p.z <= 0 || std::abs(u - cx) < 40 || p.x == 0) continue;
      f.push_back((u - cx) * p.z / p.x);
    }
  if (f.size() < 100) return std::nullopt;
  return Median(f);
}

RecordedFrame ReadOrganisedPcd(const fs::path& path) {
  pcl::PCDReader reader;
  pcl::PCLPointCloud2 header;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, data_type = 0;
  unsigned int data_index = 0;
  CB_CHECK(reader.readHeader(path.string(), header, origin, orientation, version, data_type,
                             data_index) == 0,
           path.string() << ": not a readable PCD file");
  CheckSize(path, static_cast<int>(std::min<uint32_t>(header.width, kMaxFrameSide_px + 1)),
            static_cast<int>(std::min<uint32_t>(header.height, kMaxFrameSide_px + 1)));
  CB_CHECK(header.height > 1, path.string() << ": not an organised cloud (height 1); "
                                               "sensor-compare needs the image's rows and columns");
  for (const char* name : {"x", "y", "z"})
    CB_CHECK(std::any_of(header.fields.begin(), header.fields.end(),
                         [&](const pcl::PCLPointField& f) { return f.name == name; }),
             path.string() << ": no field " << name);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  CB_CHECK(reader.read(path.string(), cloud) == 0, path.string() << ": cannot be read as a PCD");
  RecordedFrame f;
  f.depth_m.create(static_cast<int>(cloud.height), static_cast<int>(cloud.width), CV_32F);
  for (uint32_t v = 0; v < cloud.height; ++v)
    for (uint32_t u = 0; u < cloud.width; ++u) {
      const float z = cloud.at(u, v).z;
      f.depth_m.at<float>(static_cast<int>(v), static_cast<int>(u)) = std::isfinite(z) && z > 0 ? z : 0.0f;
    }
  f.focal_px = CloudFocal(cloud);
  return f;
}

// Depth as grey (near dark, 10 m white), invalid red, at `height` rows.
cv::Mat DepthPicture(const cv::Mat& depth_m, int height) {
  cv::Mat out(depth_m.size(), CV_8UC3);
  for (int r = 0; r < depth_m.rows; ++r)
    for (int c = 0; c < depth_m.cols; ++c) {
      const float z = depth_m.at<float>(r, c);
      const int g = std::clamp(static_cast<int>(z / 10.0f * 255.0f), 0, 255);
      out.at<cv::Vec3b>(r, c) = z > 0 ? cv::Vec3b(g, g, g) : cv::Vec3b(0, 0, 230);
    }
  cv::Mat scaled;
  cv::resize(out, scaled, {depth_m.cols * height / depth_m.rows, height}, 0, 0, cv::INTER_NEAREST);
  return scaled;
}

cv::Mat SideBySide(const cv::Mat& real_m, const cv::Mat& bench_m, const std::string& real_label,
                   const std::string& bench_label) {
  constexpr int kHeight = 480, kCaption = 34;
  const cv::Mat a = DepthPicture(real_m, kHeight), b = DepthPicture(bench_m, kHeight);
  cv::Mat img(kHeight + kCaption, a.cols + b.cols + 10, CV_8UC3, cv::Scalar(255, 255, 255));
  a.copyTo(img(cv::Rect(0, kCaption, a.cols, a.rows)));
  b.copyTo(img(cv::Rect(a.cols + 10, kCaption, b.cols, b.rows)));
  const cv::Scalar ink(40, 40, 40);
  cv::putText(img, real_label, {6, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
  cv::putText(img, bench_label, {a.cols + 16, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
  return img;
}

struct SideStats {
  HoleStats holes;  // averaged over the frames
  std::vector<PatchBin> noise;
  EdgeStats edges;
  RangeStats range;
};

SideStats Measure(const std::vector<cv::Mat>& frames, double focal_px, double baseline_m) {
  SideStats s;
  for (const cv::Mat& f : frames) {
    const HoleStats h = Holes(f);
    s.holes.invalid_share += h.invalid_share / frames.size();
    s.holes.border_share += h.border_share / frames.size();
    s.holes.inside_invalid_share += h.inside_invalid_share / frames.size();
    s.holes.isolated_per_valid += h.isolated_per_valid / frames.size();
  }
  s.noise = PatchNoise(frames);
  s.edges = Edges(frames, focal_px, baseline_m);
  s.range = Range(frames);
  return s;
}

std::optional<double> NonZero(double v) { return v > 0 ? std::optional<double>(v) : std::nullopt; }

std::vector<CompareRow> Rows(const SideStats& real, const SideStats& bench) {
  std::vector<CompareRow> rows = {
      {"holes", "invalid, share of the image", "", real.holes.invalid_share, bench.holes.invalid_share, 0.005},
      {"holes", "border (registration), share of the image", "", real.holes.border_share, bench.holes.border_share, 0.005},
      {"holes", "invalid inside the border, share", "", real.holes.inside_invalid_share, bench.holes.inside_invalid_share, 0.005},
      {"holes", "isolated holes (<= 4 px) per valid pixel", "", real.holes.isolated_per_valid, bench.holes.isolated_per_valid, 2e-4},
  };
  for (const PatchBin& r : real.noise)
    for (const PatchBin& b : bench.noise) {
      if (r.lo_m != b.lo_m) continue;
      const std::string bin = Format("%.1f-%.1f m", r.lo_m, r.hi_m);
      rows.push_back({"noise", "15 x 15 px plane residual, " + bin, "mm", 1e3 * r.residual_m, 1e3 * b.residual_m, 0.1});
      rows.push_back({"noise", "neighbour correlation of the residual, " + bin, "", r.correlation, b.correlation, 0.05});
    }
  const EdgeStats& re = real.edges;
  const EdgeStats& be = bench.edges;
  auto edge = [](const EdgeStats& e, double v) { return e.shadow_side_edges > 0 ? std::optional<double>(v) : std::nullopt; };
  auto other = [](const EdgeStats& e, double v) { return e.other_side_edges > 0 ? std::optional<double>(v) : std::nullopt; };
  rows.push_back({"edges", "invalid run, shadow side (far surface left), median", "px",
                  edge(re, re.shadow_side_run_px), edge(be, be.shadow_side_run_px), 0.5});
  rows.push_back({"edges", "  the same / projector geometry b f (1/z_near - 1/z_far)", "",
                  NonZero(re.shadow_side_geometry), NonZero(be.shadow_side_geometry), 0.05});
  rows.push_back({"edges", "invalid run, other side, mean", "px", other(re, re.other_side_run_px),
                  other(be, be.other_side_run_px), 0.25});
  rows.push_back({"edges", "  share of other-side edges with none", "", other(re, re.other_side_clean_share),
                  other(be, be.other_side_clean_share), 0.05});
  rows.push_back({"edges", "flying pixels per 1000 valid", "", re.flying_per_1000, be.flying_per_1000, 0.05});
  rows.push_back({"edges", "  in either outer third of the gap / in the middle third", "",
                  NonZero(re.flying_outer_per_middle), NonZero(be.flying_outer_per_middle), 0.1});
  rows.push_back({"range", "valid beyond 6 m, share of valid", "", real.range.beyond_6m_share, bench.range.beyond_6m_share, 0.01});
  rows.push_back({"range", "valid depth, median", "m", NonZero(real.range.median_m), NonZero(bench.range.median_m), 0.1});
  rows.push_back({"range", "valid depth, 99.9th percentile", "m", NonZero(real.range.p999_m), NonZero(bench.range.p999_m), 0.1});
  return rows;
}

}  // namespace

std::string CompareRow::Verdict() const {
  if (!real || !bench) return "-";
  return std::abs(*bench - *real) <= std::max(0.25 * std::abs(*real), tolerance) ? "close" : "differs";
}

RecordedFrame ReadRecordedFrame(const fs::path& path) {
  std::error_code ec;
  CB_CHECK(fs::is_regular_file(path, ec), path.string() << ": no such file");
  const std::uintmax_t bytes = fs::file_size(path, ec);
  CB_CHECK(!ec && bytes <= kMaxFrameFileBytes,
           path.string() << ": " << bytes << " bytes (at most " << kMaxFrameFileBytes << ")");
  const std::string ext = Lower(path.extension().string());
  if (ext == ".png") return ReadDepthPng(path);
  if (ext == ".pcd") return ReadOrganisedPcd(path);
  throw Error(path.string() + ": a depth frame is a 16-bit .png or an organised .pcd");
}

SensorCompareResult RunSensorCompare(const SensorCompareOptions& o) {
  CB_CHECK(!o.real.empty(), "sensor-compare: no real frame given");
  CB_CHECK(static_cast<int>(o.real.size()) <= kMaxRealFrames,
           "sensor-compare: " << o.real.size() << " frames (at most " << kMaxRealFrames << ")");
  CB_CHECK(o.frames >= 1 && o.frames <= 1000, "sensor-compare: frames must be in [1, 1000]");
  // Everything the user gave is read and checked before the bench renders anything.
  const Scenario scenario = o.scene ? LoadScenarioFile(*o.scene) : DefaultScenario();
  std::vector<cv::Mat> real;
  std::optional<double> real_focal = o.focal_px;
  int64_t pixels = 0;
  for (const fs::path& p : o.real) {
    ThrowIfInterrupted();
    RecordedFrame f = ReadRecordedFrame(p);
    CB_CHECK(real.empty() || f.depth_m.size() == real.front().size(),
             p.string() << ": " << f.depth_m.cols << " x " << f.depth_m.rows << ", the first frame "
                        << real.front().cols << " x " << real.front().rows);
    if (!real_focal) real_focal = f.focal_px;
    pixels += static_cast<int64_t>(f.depth_m.total());
    CB_CHECK(pixels <= kMaxRealPixels, p.string() << ": the frames so far hold " << pixels
                                                  << " px, more than sensor-compare takes ("
                                                  << kMaxRealPixels << ")");
    real.push_back(std::move(f.depth_m));
  }
  if (o.progress) o.progress(Format("rendering %d frames of %s...", o.frames, scenario.name.c_str()));
  render::FrameSourceConfig fc = scenario.SourceConfig();
  fc.visibility = false;
  render::FrameSource source(fc);
  const double bench_focal = source.intrinsics().fx;
  std::vector<cv::Mat> bench;
  for (int i = 0; i < o.frames; ++i) {
    ThrowIfInterrupted();
    render::SensorFrame frame;
    sim::TruthFrame truth;
    source.Next(&frame, &truth, nullptr, nullptr);
    bench.push_back(frame.depth_m.clone());
  }
  // Without a focal length of their own, the real frames are taken to be of the bench's camera.
  const double focal = real_focal.value_or(bench_focal);
  const double baseline_m = scenario.sensor.kinect_v1.baseline_m;
  SensorCompareResult r;
  r.rows = Rows(Measure(real, focal, baseline_m), Measure(bench, bench_focal, baseline_m));
  r.real_description = Format("%zu real frame%s, %d x %d, focal %.1f px%s", real.size(),
                              real.size() == 1 ? "" : "s", real.front().cols, real.front().rows, focal,
                              o.focal_px ? " (given)" : real_focal ? " (from the cloud)" : " (the bench's)");
  r.bench_description = Format("%d bench frames of %s, %d x %d %s, focal %.1f px", o.frames,
                               scenario.name.c_str(), bench.front().cols, bench.front().rows,
                               render::DepthModelName(scenario.sensor.model), bench_focal);
  r.picture = SideBySide(real.front(), bench.front(), "real: " + o.real.front().filename().string(),
                         "bench: " + scenario.name + " frame 0");
  return r;
}

std::string SensorCompareTable(const SensorCompareResult& r) {
  std::ostringstream o;
  o << "real:  " << r.real_description << "\nbench: " << r.bench_description << "\n\n";
  o << Format("%-6s %-58s %10s %10s %5s %8s\n", "", "measure", "real", "bench", "unit", "verdict");
  auto value = [](const std::optional<double>& v) { return v ? Format("%.4g", *v) : std::string("-"); };
  for (const CompareRow& row : r.rows)
    o << Format("%-6s %-58s %10s %10s %5s %8s\n", row.group.c_str(), row.measure.c_str(),
                value(row.real).c_str(), value(row.bench).c_str(), row.unit.c_str(), row.Verdict().c_str());
  int close = 0, compared = 0;
  for (const CompareRow& row : r.rows)
    if (row.real && row.bench) ++compared, close += row.Verdict() == "close";
  o << Format("\n%d of %d compared rows close (within 25 %% of the real figure or the row's "
              "tolerance); '-': a side has no such statistic (no edge wide enough, no flying pixel, "
              "no smooth tile at that depth)\n",
              close, compared);
  return o.str();
}

std::string SensorCompareCsv(const SensorCompareResult& r) {
  std::ostringstream o;
  o << "group,measure,unit,real,bench,verdict\n";
  auto value = [](const std::optional<double>& v) { return v ? Format("%.6g", *v) : std::string(); };
  for (const CompareRow& row : r.rows)
    o << row.group << ",\"" << row.measure << "\"," << row.unit << "," << value(row.real) << ","
      << value(row.bench) << "," << row.Verdict() << "\n";
  return o.str();
}

void WriteSensorCompare(const SensorCompareResult& r, const fs::path& out_dir, bool force) {
  WriteStaged(out_dir, force, "sensor-compare", [&r](const fs::path& p) {
    WriteFileAtomic(p / "sensor_compare.txt", SensorCompareTable(r));
    WriteFileAtomic(p / "sensor_compare.csv", SensorCompareCsv(r));
    WritePng(p / "sensor_compare.png", r.picture);
  });
}

}  // namespace crowdbench::apps

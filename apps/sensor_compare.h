#pragma once
// `crowdbench sensor-compare REAL… [--scene SCENARIO]`: the statistics that tell one depth
// sensor's frames from another's (apps/depth_stats.h) on a user's recorded frames and on the
// bench's frames of a matching scene, side by side, with a verdict per row — so a user can see
// where the sensor model departs from their own sensor and calibrate it. Definitions:
// docs/sensor.md, "Comparing with your own sensor".

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace crowdbench::apps {

/// Inputs are bounded before they are read.
inline constexpr std::uintmax_t kMaxFrameFileBytes = 256u << 20;
inline constexpr int kMaxFrameSide_px = 4096;
inline constexpr int kMaxRealFrames = 1000;
inline constexpr int64_t kMaxRealPixels = int64_t{64} << 20;  ///< all frames together (≈ 210 VGA)

/// One recorded depth frame: planar depth (CV_32F, metres, 0 = invalid).
struct RecordedFrame {
  cv::Mat depth_m;
  /// The focal length the frame's own data gives (an organised cloud's x / z against its
  /// column), or empty (a depth image).
  std::optional<double> focal_px;
};

/// Reads a 16-bit depth PNG (millimetres, 0 = invalid) or an organised PCD (x y z …; z is the
/// planar depth, NaN invalid).
/// @throws Error (one line naming the file) when the file is missing, too large, of another
/// kind, not organised, or not 16-bit.
RecordedFrame ReadRecordedFrame(const std::filesystem::path& path);

struct SensorCompareOptions {
  std::vector<std::filesystem::path> real;     ///< the user's frames, all of one size
  std::optional<std::filesystem::path> scene;  ///< the bench's scenario (built-in default: empty)
  int frames = 10;                             ///< bench frames from the scenario's start
  std::optional<double> focal_px;  ///< the real frames' focal length (default: from the data)
  std::function<void(const std::string&)> progress;  ///< a line once the input is read (optional)
};

/// One statistic on both sides. `tolerance`: the verdict is "close" when the two differ by at
/// most 25 % of the real value or by this much, "differs" otherwise, "-" when a side has none.
struct CompareRow {
  std::string group, measure, unit;
  std::optional<double> real, bench;
  double tolerance = 0;
  std::string Verdict() const;
};

struct SensorCompareResult {
  std::vector<CompareRow> rows;
  std::string real_description, bench_description;
  cv::Mat picture;  ///< the first real and the first bench frame side by side, for people
};

/// @throws Error on bad input (before any rendering); Interrupted between frames.
SensorCompareResult RunSensorCompare(const SensorCompareOptions& options);

std::string SensorCompareTable(const SensorCompareResult& r);
std::string SensorCompareCsv(const SensorCompareResult& r);
/// Writes sensor_compare.txt, sensor_compare.csv and sensor_compare.png (staged).
void WriteSensorCompare(const SensorCompareResult& r, const std::filesystem::path& out_dir,
                        bool force);

}  // namespace crowdbench::apps

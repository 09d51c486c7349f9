#pragma once
// `crowdbench sensor-check`: the sensor models measured on rendered calibration scenes against
// their own formulas — a flat wall straight on and turned by 30° and 60°, a box in front of a
// wall — as a table, CSV files and a plot. Definitions: docs/sensor.md.
//
// Each scene is rendered once (it does not move); the sensor model is applied to that render
// `frames` times with different frame indices, as a still scene would be seen frame after frame.

#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "render/depth_sensor.h"

namespace crowdbench::apps {

struct SensorCheckOptions {
  std::vector<render::DepthModel> models{render::DepthModel::kKinectV1,
                                         render::DepthModel::kKinectV2};
  std::vector<double> wall_distances_m{0.55, 0.75, 1.0, 1.4, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0};
  std::vector<double> turned_distances_m{1.0, 2.0, 3.0};  ///< walls turned by 30° and 60°
  std::vector<std::pair<double, double>> boxes_m{{1.0, 2.0}, {1.0, 3.0}, {1.5, 4.0}, {2.0, 5.0}};
  /// v1: a person's front at these distances (the real frames: 0.8–1.0 m, and 1.8–3.1 m).
  std::vector<double> person_distances_m{0.9, 2.5};
  int frames = 40;  ///< the correlated noise has few independent samples per frame
  uint64_t seed = 1;
};

/// A wall: measured spread over time of each pixel's depth over the central 64 × 64 px, and how
/// the error (measured − ideal) is shaped in space within one frame.
struct NoiseRow {
  std::string model;
  double distance_m = 0;   ///< wall centre, along the optical axis
  double angle_deg = 0;    ///< incidence at the image centre
  double z_mean_m = 0;     ///< mean ideal depth of the region
  double sigma_m = 0;      ///< temporal spread, every effect of the model on (RMS over pixels)
  double sigma_axial_m = 0;   ///< the same with lateral noise off
  double sigma_model_m = 0;   ///< the axial formula, RMS over the region's pixels
  double step_m = 0;       ///< measured output step (straight-on walls; 0 otherwise)
  double step_model_m = 0; ///< the lattice's step at z_mean
  double valid_share = 0;  ///< of the region's pixels
  /// Straight-on walls, every effect on, per frame and then averaged over frames: the
  /// correlation of horizontally neighbouring pixels' errors; the RMS left on the central
  /// 15 × 15 px patch after a least-squares plane fit.
  double neighbour_correlation = 0;
  double patch_residual_m = 0;
  /// The neighbour correlation of that patch's residual (sensor-compare's tile statistic).
  double patch_correlation = 0;
  /// RMS over the region of each pixel's error averaged over the frames: what stays put from
  /// frame to frame (the device's systematic error; plus σ / √frames of noise).
  double fixed_error_m = 0;
};

/// Figures measured on real frames (docs/sensor.md) that the bench's walls are held against.
struct RealFrameFigure {
  std::string model;
  double distance_m;
  double neighbour_correlation;
  double patch_residual_m;  ///< 0: not measured
};
const std::vector<RealFrameFigure>& RealFrameFigures();

/// A box before a wall: the projector shadow band left of the box.
struct ShadowRow {
  double box_m = 0, wall_m = 0;
  double width_px = 0;            ///< measured, median over the box's middle rows
  double width_sd_px = 0;         ///< its spread over those rows and the frames (ragged edge)
  double predicted_px = 0;        ///< b f (1/z_box − 1/z_wall)
  bool other_side_clear = true;   ///< no shadow pixel right of the box
  /// The box's right edge (away from the shadow): invalid pixels across it per row (the run
  /// that includes the box's last column or the wall's first), and the share of rows with none.
  double clean_side_mean_px = 0;
  double clean_side_zero_share = 0;
};

/// Holes: the invalid pixels of a region where the geometry would let the sensor measure. A
/// person standing before the sensor, facing it (v1): inside the person (its silhouette less
/// 3 px, so that the edges do not count) and inside its head (above 0.87 of the stature); a wall
/// filling the image (v2): its four 64 × 64 px corners and the whole image. Held against real
/// frames' figures (RealHoleFigures).
struct HoleRow {
  std::string model, scene, region;
  double distance_m = 0;
  double share = 0;  ///< of the region's pixels, over the frames
  int pixels = 0;    ///< the region's size in one frame
};

/// A real frame's figure for a HoleRow: a single figure (lo = hi) or the range over several
/// people. `not_comparable`: why the bench's scene cannot reproduce it (empty: it can).
struct RealHoleFigure {
  std::string model, scene, region;
  double lo, hi;
  std::string not_comparable;
};
const std::vector<RealHoleFigure>& RealHoleFigures();

struct ReasonRow {
  std::string model, scene;
  std::map<std::string, double> share;  ///< per InvalidReasonName, of all pixels
};

struct SensorCheckResult {
  std::vector<NoiseRow> noise;
  std::vector<ShadowRow> shadow;
  std::vector<HoleRow> holes;
  std::vector<ReasonRow> reasons;
  cv::Mat box_reasons;  ///< reason picture of the first box scene (v1), for people
  std::string gl_renderer;
};

/// @throws Error when a scene cannot be rendered; Interrupted (between frames) on SIGINT / SIGTERM.
SensorCheckResult RunSensorCheck(const SensorCheckOptions& options);

std::string SensorCheckTable(const SensorCheckResult& r);
std::string NoiseCsv(const SensorCheckResult& r);
std::string ShadowCsv(const SensorCheckResult& r);
std::string ReasonsCsv(const SensorCheckResult& r);
/// σ_z and the quantisation step against distance, measured (points) and modelled (curves).
cv::Mat SensorCheckPlot(const SensorCheckResult& r);

/// Writes sensor_noise.csv, sensor_shadow.csv, sensor_reasons.csv, sensor_check.png and
/// box_reasons.png into `out_dir` (staged: a failure leaves an existing folder as it was).
void WriteSensorCheck(const SensorCheckResult& r, const std::filesystem::path& out_dir,
                      bool force);

}  // namespace crowdbench::apps

#include "apps/runner.h"

#include <unistd.h>

#include <cstdio>
#include <memory>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "apps/report.h"
#include "common/error.h"
#include "common/files.h"
#include "common/stopwatch.h"
#include "perception/euclidean_clusters.h"
#include "render/frame_source.h"

namespace crowdbench::apps {
namespace fs = std::filesystem;
namespace {

std::unique_ptr<perception::Method> MakeMethod(const std::string& name, const Scenario& s) {
  if (name == "euclidean_clusters")
    return std::make_unique<perception::EuclideanClusters>(s.euclidean_clusters);
  CB_FAIL("unknown perception method '" << name << "' (allowed: euclidean_clusters)");
}

void WritePng(const fs::path& path, const cv::Mat& image) {
  std::vector<uchar> bytes;
  CB_CHECK(cv::imencode(".png", image, bytes), "cannot encode " << path.string());
  WriteFileAtomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

// RGB with the ground truth and the first method's detections drawn in.
cv::Mat Overlay(const render::SensorFrame& frame, const sim::TruthFrame& truth,
                const perception::PerceptionOutput* out, const scoring::FrameScore* score,
                const scoring::ScoringConfig& sc) {
  cv::Mat img = frame.bgr.clone();
  // Invalid depth tinted dark blue, so a user sees where the sensor is blind.
  for (int r = 0; r < img.rows; ++r) {
    const uint8_t* why = frame.invalid.ptr<uint8_t>(r);
    cv::Vec3b* px = img.ptr<cv::Vec3b>(r);
    for (int c = 0; c < img.cols; ++c)
      if (why[c]) px[c] = cv::Vec3b(px[c][0] / 2 + 60, px[c][1] / 2, px[c][2] / 2);
  }
  std::vector<bool> missed(truth.agents.size(), false);
  if (score)
    for (int a : score->missed_agents) missed[a] = true;
  for (size_t a = 0; a < truth.agents.size(); ++a) {
    const sim::AgentTruth& t = truth.agents[a];
    if (t.box.empty()) continue;
    const int req = scoring::AgentRequirement(t, sc);
    const cv::Scalar colour = req < 2 ? cv::Scalar(160, 160, 160)
                              : missed[a] ? cv::Scalar(0, 0, 255)
                                          : cv::Scalar(0, 200, 0);
    cv::rectangle(img, {t.box.x0, t.box.y0}, {t.box.x1, t.box.y1}, colour, 1);
    char label[64];
    std::snprintf(label, sizeof label, "%d %.0f%%", t.id, 100 * t.visibility);
    cv::putText(img, label, {t.box.x0 + 2, std::max(10, t.box.y0 - 3)}, cv::FONT_HERSHEY_SIMPLEX,
                0.35, colour, 1, cv::LINE_AA);
  }
  if (out) {
    const Eigen::Isometry3d X_CW = frame.X_WC.inverse();
    std::vector<bool> false_det(out->detections.size(), false);
    if (score)
      for (int d : score->false_detections) false_det[d] = true;
    for (size_t d = 0; d < out->detections.size(); ++d) {
      const auto& det = out->detections[d];
      const Eigen::Vector3d foot_C = X_CW * Eigen::Vector3d(det.p_W.x(), det.p_W.y(), 0.0);
      const Eigen::Vector3d top_C =
          X_CW * Eigen::Vector3d(det.p_W.x(), det.p_W.y(), std::max(det.height_m, 0.5));
      if (foot_C.z() <= 0.1 || top_C.z() <= 0.1) continue;
      const Eigen::Vector2d f = frame.intrinsics.Project(foot_C), t = frame.intrinsics.Project(top_C);
      const cv::Scalar colour = false_det[d] ? cv::Scalar(255, 0, 255) : cv::Scalar(255, 255, 0);
      cv::line(img, {int(f.x()), int(f.y())}, {int(t.x()), int(t.y())}, colour, 2, cv::LINE_AA);
      cv::circle(img, {int(f.x()), int(f.y())}, 5, colour, 2, cv::LINE_AA);
    }
  }
  return img;
}

void Progress(int done, int total, double elapsed_s) {
  const int width = 30;
  const int filled = total ? width * done / total : width;
  std::fprintf(stderr, "\r[%.*s%*s] %d/%d frames  %.1f frames/s ", filled,
               "##############################", width - filled, "", done, total,
               elapsed_s > 0 ? done / elapsed_s : 0.0);
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

}  // namespace

namespace {
RunResult Run(const Scenario& scenario, const RunOptions& options, std::optional<StagedDir>& staged);
}  // namespace

RunResult RunScenario(const Scenario& scenario, const RunOptions& options) {
  std::optional<StagedDir> staged;
  try {
    return Run(scenario, options, staged);
  } catch (const Error& e) {
    // Name the output folder the user gave, not its temporary twin.
    std::string message = e.what();
    if (staged) {
      const std::string tmp = staged->path().string(), out = options.out_dir.string();
      for (size_t at; (at = message.find(tmp)) != std::string::npos;)
        message.replace(at, tmp.size(), out);
    }
    throw Error(message);
  }
}

namespace {

RunResult Run(const Scenario& scenario, const RunOptions& options,
              std::optional<StagedDir>& staged) {
  Stopwatch wall;
  RunResult run;
  run.scenario = scenario;
  run.frames = options.frames > 0 ? options.frames : scenario.frame_count();
  const bool save_frames = options.save_frames || scenario.save_frames;
  const bool writing = !options.out_dir.empty();
  // Methods are built (and their configs checked) before anything is written.
  std::vector<std::unique_ptr<perception::Method>> methods;
  for (const std::string& name : scenario.methods) {
    methods.push_back(MakeMethod(name, scenario));
    run.methods.push_back({name, {}, {}, {}});
  }
  // Results go to a temporary folder beside the output and are renamed into place at the end.
  if (writing) staged.emplace(options.out_dir, options.force);
  const fs::path out = writing ? staged->path() : fs::path();
  render::FrameSourceConfig source_config;
  source_config.world = scenario.world;
  source_config.sensor = scenario.sensor;
  source_config.frame_rate_hz = scenario.frame_rate_hz;
  source_config.visibility = scenario.visibility;
  render::FrameSource source(source_config);
  if (writing && save_frames) fs::create_directories(out / "frames");
  run.gl_renderer = source.gl_description();
  run.width_px = source.intrinsics().width;
  run.height_px = source.intrinsics().height;
  if (writing) {
    WriteFileAtomic(out / "scene.xml", source.world().mjcf());
    WriteFileAtomic(out / "scenario.yaml", options.scenario_yaml);
  }

  run.stage_order = {"sim", "render_rgb", "depth", "segmentation", "sensor", "ground_truth"};
  for (const auto& m : run.methods) run.stage_order.push_back("perception:" + m.name);
  run.stage_order.push_back("scoring");
  std::vector<double> invalid_count(render::kInvalidReasonCount, 0.0);
  double pixel_count = 0;

  render::SensorFrame frames[2];
  for (int i = 0; i < run.frames; ++i) {
    render::SensorFrame& frame = frames[i % 2];
    const render::SensorFrame* previous = i > 0 ? &frames[(i + 1) % 2] : nullptr;
    sim::TruthFrame truth;
    render::FrameTimings ft;
    source.Next(&frame, &truth, nullptr, &ft);
    run.stage_ms["sim"].push_back(ft.sim_ms);
    run.stage_ms["render_rgb"].push_back(ft.rgb_ms);
    run.stage_ms["depth"].push_back(ft.depth_ms);
    run.stage_ms["segmentation"].push_back(ft.segmentation_ms);
    run.stage_ms["sensor"].push_back(ft.sensor_ms);
    run.stage_ms["ground_truth"].push_back(ft.truth_ms);
    run.visibility_passes.push_back(ft.visibility_passes);
    for (int r = 0; r < frame.invalid.rows; ++r) {
      const uint8_t* why = frame.invalid.ptr<uint8_t>(r);
      for (int c = 0; c < frame.invalid.cols; ++c) invalid_count[why[c]] += 1;
    }
    pixel_count += frame.invalid.total();

    double scoring_ms = 0;
    for (size_t m = 0; m < methods.size(); ++m) {
      Stopwatch sw;
      perception::PerceptionOutput out = methods[m]->Process(frame, previous);
      run.stage_ms["perception:" + run.methods[m].name].push_back(sw.Lap());
      run.methods[m].scores.push_back(scoring::ScoreFrame(truth, out, scenario.scoring));
      scoring_ms += sw.Lap();
      run.methods[m].outputs.push_back(std::move(out));
    }
    run.stage_ms["scoring"].push_back(scoring_ms);

    if (writing && save_frames) {
      char stem[32];
      std::snprintf(stem, sizeof stem, "%06d", i);
      const fs::path dir = out / "frames";
      WritePng(dir / (std::string(stem) + "_rgb.png"), frame.bgr);
      cv::Mat depth_mm;
      frame.depth_m.convertTo(depth_mm, CV_16U, 1000.0);
      WritePng(dir / (std::string(stem) + "_depth.png"), depth_mm);
      const bool any = !run.methods.empty();
      WritePng(dir / (std::string(stem) + "_overlay.png"),
               Overlay(frame, truth, any ? &run.methods[0].outputs.back() : nullptr,
                       any ? &run.methods[0].scores.back() : nullptr, scenario.scoring));
    }
    run.truth.push_back(std::move(truth));
    if (options.progress) Progress(i + 1, run.frames, wall.ElapsedMs() / 1000.0);
  }
  for (auto& m : run.methods) m.summary = scoring::Summarise(m.scores);
  for (int r = 0; r < render::kInvalidReasonCount; ++r)
    if (r != 0)
      run.invalid_fraction[render::InvalidReasonName(static_cast<render::InvalidReason>(r))] =
          pixel_count > 0 ? invalid_count[r] / pixel_count : 0.0;
  run.wall_s = wall.ElapsedMs() / 1000.0;
  if (writing) {
    WriteFileAtomic(out / "frames.csv", FramesCsv(run));
    WriteFileAtomic(out / "truth.csv", TruthCsv(run));
    WriteFileAtomic(out / "detections.csv", DetectionsCsv(run));
    WriteFileAtomic(out / "timings.csv", TimingsCsv(run));
    WriteFileAtomic(out / "report.json", ReportJson(run));
    staged->Commit();
  }
  return run;
}

}  // namespace

}  // namespace crowdbench::apps

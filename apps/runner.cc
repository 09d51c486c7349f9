#include "apps/runner.h"

#include <algorithm>
#include <cmath>
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "apps/methods.h"
#include "apps/pictures.h"
#include "apps/report.h"
#include "apps/tracking_plot.h"
#include "apps/head_plot.h"
#include "common/error.h"
#include "common/files.h"
#include "common/interrupt.h"
#include "common/progress.h"
#include "common/stopwatch.h"
#include "perception/crowd_flow/output.h"
#include "render/frame_source.h"

namespace crowdbench::apps {
namespace fs = std::filesystem;
namespace {

const perception::MethodInfo& MethodOf(const std::string& name) {
  const perception::MethodInfo* info = BuiltInMethods().Find(name);
  CB_CHECK(info != nullptr, "unknown perception method '" << name << "'");
  return *info;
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
    throw Error(staged ? staged->InUserTerms(e.what()) : std::string(e.what()));
  }
}

namespace {

using Methods = std::vector<std::unique_ptr<perception::Method>>;

/// The run's methods, built (and their configs checked) before anything is written, and their
/// entries in the result.
Methods MakeMethods(const Scenario& scenario, RunResult* run) {
  Methods methods;
  for (const std::string& name : scenario.methods) {
    const perception::MethodInfo& info = MethodOf(name);
    methods.push_back(info.make(scenario.method_configs.At(name)));
    MethodRun& method = run->methods.emplace_back();
    method.name = name;
    method.groups = info.capabilities.reports_groups;
    method.heads = info.capabilities.head_estimates;
  }
  return methods;
}

/// Where the run writes: a temporary folder beside the output, renamed into place at the end;
/// empty when nothing is written.
fs::path OpenOutputs(const RunOptions& options, bool save_frames, std::optional<StagedDir>& staged) {
  if (options.out_dir.empty()) return {};
  staged.emplace(options.out_dir, options.force, "run");
  if (save_frames) fs::create_directories(staged->path() / "frames");
  return staged->path();
}

/// The sensor and the scene: into the result, and scene.xml and scenario.yaml into `out`.
void DescribeSource(render::FrameSource& source, const RunOptions& options,
                    const fs::path& out, RunResult* run) {
  run->gl_renderer = source.gl_description();
  run->width_px = source.intrinsics().width;
  run->height_px = source.intrinsics().height;
  if (out.empty()) return;
  WriteFileAtomic(out / "scene.xml", source.world().mjcf());
  WriteFileAtomic(out / "scenario.yaml", options.scenario_yaml);
}

std::vector<std::string> StageOrder(const Scenario& scenario, const std::vector<MethodRun>& methods) {
  std::vector<std::string> order = {"sim", "render_rgb", "depth", "segmentation"};
  if (scenario.sensor.NeedsProjectorDepth()) order.push_back("projector");
  for (const char* stage : {"sensor_depth", "sensor_color", "cloud", "ground_truth"})
    order.push_back(stage);
  for (const auto& m : methods) order.push_back("perception:" + m.name);
  order.push_back("scoring");
  return order;
}

/// Invalid pixels by reason, over all frames.
struct InvalidTally {
  std::vector<double> count = std::vector<double>(render::kInvalidReasonCount, 0.0);
  double pixels = 0;

  void Add(const cv::Mat& invalid) {
    for (int r = 0; r < invalid.rows; ++r) {
      const uint8_t* why = invalid.ptr<uint8_t>(r);
      for (int c = 0; c < invalid.cols; ++c) count[why[c]] += 1;
    }
    pixels += invalid.total();
  }
};

/// What the frame loop carries from one frame to the next.
struct FrameLoop {
  render::SensorFrame frames[2];  // this frame and the previous one
  render::TruthImages images;     // the segmentation, for the group methods' Detected measure
  bool any_groups = false;        // whether a method needs `images`
  scoring::CrowdScoringConfig crowd_scoring;
  cv::VideoWriter video;          // crowd_flow's pictures, with --save-frames
  InvalidTally invalid;
};

void RecordSourceTimes(const render::FrameTimings& ft, bool projector, RunResult* run) {
  StageTimes& ms = run->stage_ms;
  ms["sim"].push_back(ft.sim_ms);
  ms["render_rgb"].push_back(ft.rgb_ms);
  ms["depth"].push_back(ft.depth_ms);
  ms["segmentation"].push_back(ft.segmentation_ms);
  if (projector) ms["projector"].push_back(ft.projector_ms);
  ms["sensor_depth"].push_back(ft.sensor_depth_ms);
  ms["sensor_color"].push_back(ft.sensor_color_ms);
  ms["cloud"].push_back(ft.cloud_ms);
  ms["ground_truth"].push_back(ft.truth_ms);
  run->visibility_passes.push_back(ft.visibility_passes);
}

/// The ground truth in the frame the methods work in: the world as the robot's odometry places
/// it. Methods place what they see through the odometry pose, so a detection on a person lies
/// on that person's truth mapped the same way; drift is the robot's localisation error, not a
/// perception error, and report.json gives it apart (docs/robot.md).
sim::TruthFrame InOdometryFrame(const sim::TruthFrame& truth) {
  const auto pose = [](const sim::FloorPose& p) { return robot::Pose2{p.p_m, p.theta_rad}.X_WB(); };
  const Eigen::Isometry3d T = pose(truth.robot.odometry_W) * pose(truth.robot.pose_W).inverse();
  if (T.isApprox(Eigen::Isometry3d::Identity(), 0.0)) return truth;
  sim::TruthFrame seen = truth;
  const double turn = std::atan2(T.linear()(1, 0), T.linear()(0, 0));
  for (sim::AgentTruth& a : seen.agents) {
    a.p_W = (T * Eigen::Vector3d(a.p_W.x(), a.p_W.y(), 0.0)).head<2>();
    a.v_W = T.linear().topLeftCorner<2, 2>() * a.v_W;
    a.head_W = T * a.head_W;
    a.centroid_W = T * a.centroid_W;
    a.visible_centroid_W = T * a.visible_centroid_W;
    a.match_W = (T * Eigen::Vector3d(a.match_W.x(), a.match_W.y(), 0.0)).head<2>();
    for (sim::PersonTruth& p : a.people) {
      p.head_W = T * p.head_W;
      p.head_top_W = T * p.head_top_W;
      p.torso_W = T * p.torso_W;
      p.feet_W = (T * Eigen::Vector3d(p.feet_W.x(), p.feet_W.y(), 0.0)).head<2>();
    }
    a.heading_rad = robot::WrapAngle_rad(a.heading_rad + turn);
  }
  return seen;
}

/// A method's stages scored on one frame (any class, and class-aware), with the class and depth checks.
void ScoreStages(const sim::TruthFrame& truth, const perception::PerceptionOutput& out,
                 const scoring::ScoringConfig& config, MethodRun* method) {
  for (const perception::StageDetections& stage : out.stages) {
    auto it = std::find_if(method->stages.begin(), method->stages.end(),
                           [&](const StageRun& s) { return s.name == stage.name; });
    if (it == method->stages.end()) {
      it = method->stages.insert(method->stages.end(), StageRun());
      it->name = stage.name;
    }
    const scoring::FrameScore any = scoring::ScoreDetections(truth, stage.detections, config);
    for (const scoring::Match& m : any.matches) {
      const perception::Detection& d = stage.detections[m.detection];
      const sim::AgentTruth& a = truth.agents[m.agent];
      ++it->class_checked;
      it->class_correct += d.class_name == a.seed_class;
      ++it->class_confusion[a.seed_class][d.class_name];
      if (d.depth_m) ++it->depth_checked, it->depth_abs_error_sum_m += std::abs(*d.depth_m - a.centroid_depth_m);
    }
    it->any_class.push_back(any);
    it->same_class.push_back(scoring::ScoreFrameByClass(truth, stage.detections, config));
  }
}

/// Every method on the frame, each output scored against the frame's ground truth.
void PerceiveAndScore(Methods& methods, const render::SensorFrame& frame,
                      const render::SensorFrame* previous, const sim::TruthFrame& true_frame,
                      const FrameLoop& loop, RunResult* run) {
  const sim::TruthFrame truth = InOdometryFrame(true_frame);
  double scoring_ms = 0;
  for (size_t m = 0; m < methods.size(); ++m) {
    MethodRun& method = run->methods[m];
    Stopwatch sw;
    perception::PerceptionOutput out = methods[m]->Process(frame, previous);
    run->stage_ms["perception:" + method.name].push_back(sw.Lap());
    method.scores.push_back(scoring::ScoreFrame(truth, out, run->scenario.scoring));
    ScoreStages(truth, out, run->scenario.scoring, &method);
    method.tracking_frames.push_back(scoring::ToTrackingFrame(truth, out.detections, run->scenario.scoring));
    method.tracked = method.tracked || !method.tracking_frames.back().tracks.empty();
    if (method.groups)
      method.crowd_scores.push_back(
          scoring::ScoreCrowdFrame(truth, loop.images.agent_index, out, loop.crowd_scoring));
    if (method.heads) {
      // Heads in the odometry frame, as the detections are (distances do not change).
      const auto labels = scoring::HeadLabelsOf(truth.index, truth.agents, frame.X_WC.translation(),
                                                run->scenario.scoring);
      method.head_labels.insert(method.head_labels.end(), labels.begin(), labels.end());
      for (const auto* list : {&out.detections, &out.rejected}) {  // the curve runs over every score
        const auto found = scoring::HeadDetectionsOf(truth.index, *list);
        method.head_detections.insert(method.head_detections.end(), found.begin(), found.end());
      }
    }
    scoring_ms += sw.Lap();
    method.outputs.push_back(std::move(out));
  }
  run->stage_ms["scoring"].push_back(scoring_ms);
}

/// crowd_flow's flow and groups pictures of the frame, and the two side by side in the video.
void SaveCrowdFlowPictures(const fs::path& dir, const std::string& stem,
                           const render::SensorFrame& frame, const sim::TruthFrame& truth,
                           const RunResult& run, cv::VideoWriter* video) {
  for (const MethodRun& m : run.methods) {
    if (m.outputs.back().Extension<perception::crowd_flow::CrowdFlowOutput>() == nullptr) continue;
    const cv::Mat flow_img = DrawFlowOverlay(frame, m.outputs.back());
    const cv::Mat groups_img = DrawGroupsTopDown(run.scenario, truth, m.outputs.back());
    WritePng(dir / (stem + "_flow.png"), flow_img);
    WritePng(dir / (stem + "_groups.png"), groups_img);
    // The same two side by side as a video (OpenCV's own MJPEG writer: no codec needed).
    cv::Mat side;
    cv::resize(groups_img, side, {groups_img.cols * flow_img.rows / groups_img.rows, flow_img.rows});
    cv::Mat both;
    cv::hconcat(flow_img, side, both);
    if (!video->isOpened()) {
      const fs::path path = dir.parent_path() / (m.name + ".avi");
      video->open(path.string(), cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                  run.scenario.frame_rate_hz, both.size());
      CB_CHECK(video->isOpened(), "cannot write " << path.string());
    }
    video->write(both);
    break;
  }
}

/// The --save-frames pictures of frame `i` into `dir`.
void SaveFramePictures(const fs::path& dir, int i, const render::SensorFrame& frame,
                       const sim::TruthFrame& truth, const RunResult& run, cv::VideoWriter* video) {
  char stem_chars[32];
  std::snprintf(stem_chars, sizeof stem_chars, "%06d", i);
  const std::string stem = stem_chars;
  WritePng(dir / (stem + "_rgb.png"), frame.bgr);
  cv::Mat depth_mm;
  frame.depth_m.convertTo(depth_mm, CV_16U, 1000.0);
  WritePng(dir / (stem + "_depth.png"), depth_mm);
  // Why each pixel has no depth: the codes (render::InvalidReason) and a picture of them.
  WritePng(dir / (stem + "_reason.png"), frame.invalid);
  WritePng(dir / (stem + "_invalid.png"), render::ReasonImage(frame.invalid));
  const bool any = !run.methods.empty();
  const perception::PerceptionOutput* out = any ? &run.methods[0].outputs.back() : nullptr;
  const scoring::FrameScore* score = any ? &run.methods[0].scores.back() : nullptr;
  WritePng(dir / (stem + "_overlay.png"),
           DrawOverlay(frame, truth, out, score, run.scenario.scoring));
  WritePng(dir / (stem + "_topdown.png"), DrawTopDown(run.scenario, truth, out, score));
  SaveCrowdFlowPictures(dir, stem, frame, truth, run, video);
}

/// One frame: rendered and sensed, perceived, scored, its pictures saved when `frames_dir` is
/// given, its ground truth kept.
void StepFrame(int i, render::FrameSource& source, Methods& methods, const fs::path& frames_dir,
               FrameLoop* loop, RunResult* run) {
  render::SensorFrame& frame = loop->frames[i % 2];
  const render::SensorFrame* previous = i > 0 ? &loop->frames[(i + 1) % 2] : nullptr;
  sim::TruthFrame truth;
  render::FrameTimings ft;
  source.Next(&frame, &truth, loop->any_groups ? &loop->images : nullptr, &ft);
  RecordSourceTimes(ft, run->scenario.sensor.NeedsProjectorDepth(), run);
  loop->invalid.Add(frame.invalid);
  PerceiveAndScore(methods, frame, previous, truth, *loop, run);
  if (!frames_dir.empty()) SaveFramePictures(frames_dir, i, frame, truth, *run, &loop->video);
  run->truth.push_back(std::move(truth));
}

/// Per method the summaries over all frames (with the group methods' splits and merges against
/// the motion model's), and the invalid-pixel fractions.
void Summarise(const InvalidTally& invalid, std::vector<crowds::GroupEvent> group_events,
               const scoring::CrowdScoringConfig& crowd_scoring, RunResult* run) {
  run->group_events = std::move(group_events);
  const std::vector<perception::GroupChange> true_changes =
      scoring::TrueGroupChanges(run->group_events);
  for (auto& m : run->methods) {
    m.summary = scoring::Summarise(m.scores);
    for (StageRun& stage : m.stages) {
      stage.any_class_summary = scoring::Summarise(stage.any_class);
      stage.same_class_summary = scoring::Summarise(stage.same_class);
    }
    if (m.heads) {
      const scoring::HeadScoreConfig& config = run->scenario.head_scoring;
      m.head_score = scoring::ScoreHeads(m.head_detections, m.head_labels, config);
      if (std::any_of(m.head_detections.begin(), m.head_detections.end(),
                      [](const scoring::HeadDetection& d) { return d.box_W.has_value(); })) {
        scoring::HeadScoreConfig other = config;
        other.distance = config.distance == scoring::HeadDistance::kBox ? scoring::HeadDistance::kCentre
                                                                        : scoring::HeadDistance::kBox;
        m.head_score_other = scoring::ScoreHeads(m.head_detections, m.head_labels, other);
      }
    }
    if (m.tracked) {
      const double radius_m = run->scenario.scoring.tracking_radius_m;
      m.clear_mot = scoring::ClearMot(m.tracking_frames, radius_m);
      m.hota = scoring::Hota(m.tracking_frames, radius_m);
    }
    if (!m.groups) continue;
    m.crowd_summary = scoring::SummariseCrowd(m.crowd_scores, crowd_scoring);
    std::vector<perception::GroupChange> reported;
    for (const auto& out : m.outputs)
      reported.insert(reported.end(), out.group_changes.begin(), out.group_changes.end());
    m.crowd_summary.changes = scoring::ScoreChanges(true_changes, reported);
  }
  for (int r = 0; r < render::kInvalidReasonCount; ++r)
    if (r != 0)
      run->invalid_fraction[render::InvalidReasonName(static_cast<render::InvalidReason>(r))] =
          invalid.pixels > 0 ? invalid.count[r] / invalid.pixels : 0.0;
}

void WriteResults(const RunResult& run, const fs::path& out) {
  WriteFileAtomic(out / "frames.csv", FramesCsv(run));
  WriteFileAtomic(out / "truth.csv", TruthCsv(run));
  WriteFileAtomic(out / "group_events.csv", GroupEventsCsv(run));
  WriteFileAtomic(out / "crowd.csv", CrowdCsv(run));
  WriteFileAtomic(out / "robot.csv", RobotCsv(run));
  WriteFileAtomic(out / "health.csv", HealthCsv(run));
  WriteFileAtomic(out / "detections.csv", DetectionsCsv(run));
  WriteFileAtomic(out / "timings.csv", TimingsCsv(run));
  const bool any = !run.methods.empty();
  WritePng(out / "topdown.png",
           DrawTopDownRun(run.scenario, run.truth, any ? &run.methods[0].outputs : nullptr,
                          any ? &run.methods[0].scores : nullptr));
  for (const MethodRun& m : run.methods) {
    if (HasTrackingPlot(m))
      WritePng(out / (m.name + "_tracking.png"), DrawTrackingPlot(m, run.scenario.scoring.tracking_radius_m));
    if (m.heads) WritePng(out / (m.name + "_heads.png"), DrawHeadCurve(m.name, m.head_score));
  }
  WriteFileAtomic(out / "report.json", ReportJson(run));
}

/// Open the outputs, step every frame (stopping between frames on SIGINT / SIGTERM), summarise,
/// write and put the folder in place.
RunResult Run(const Scenario& scenario, const RunOptions& options,
              std::optional<StagedDir>& staged) {
  Stopwatch wall;
  RunResult run;
  run.scenario = scenario;
  run.frames = options.frames > 0 ? options.frames : scenario.frame_count();
  const bool save_frames = options.save_frames || scenario.save_frames;
  Methods methods = MakeMethods(scenario, &run);
  const fs::path out = OpenOutputs(options, save_frames, staged);
  render::FrameSource source(scenario.SourceConfig());
  DescribeSource(source, options, out, &run);
  run.stage_order = StageOrder(scenario, run.methods);

  FrameLoop loop;
  for (const auto& m : run.methods) loop.any_groups = loop.any_groups || m.groups;
  loop.crowd_scoring = scenario.CrowdScoring();
  const fs::path frames_dir = !out.empty() && save_frames ? out / "frames" : fs::path();
  for (int i = 0; i < run.frames; ++i) {
    ThrowIfInterrupted();
    StepFrame(i, source, methods, frames_dir, &loop, &run);
    if (options.progress) ProgressBar(i + 1, run.frames, wall.ElapsedMs() / 1000.0, "frames");
  }
  loop.video.release();
  Summarise(loop.invalid, source.world().crowd().group_events(), loop.crowd_scoring, &run);
  run.density_stats = source.world().crowd().DensityStats();
  run.wall_s = wall.ElapsedMs() / 1000.0;
  if (!out.empty()) {
    ThrowIfInterrupted();
    WriteResults(run, out);
    ThrowIfInterrupted();
    staged->Commit();
  }
  return run;
}

}  // namespace

}  // namespace crowdbench::apps

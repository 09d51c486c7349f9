#include "apps/runner.h"

#include <unistd.h>

#include <cstdio>
#include <memory>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "apps/pictures.h"
#include "perception/hog_people.h"
#include "apps/report.h"
#include "common/error.h"
#include "common/files.h"
#include "common/interrupt.h"
#include "common/stopwatch.h"
#include "perception/euclidean_clusters.h"
#include "render/frame_source.h"

namespace crowdbench::apps {
namespace fs = std::filesystem;
namespace {

std::unique_ptr<perception::Method> MakeMethod(const std::string& name, const Scenario& s) {
  if (name == "euclidean_clusters")
    return std::make_unique<perception::EuclideanClusters>(s.euclidean_clusters);
  if (name == "crowd_flow") return std::make_unique<crowdflow::CrowdFlowMethod>(s.crowd_flow);
  if (name == "hog") return std::make_unique<perception::HogPeople>(perception::HogPeopleConfig{});
  CB_FAIL("unknown perception method '" << name << "' (allowed: euclidean_clusters, crowd_flow, hog)");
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
    throw Error(staged ? staged->InUserTerms(e.what()) : std::string(e.what()));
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
    run.methods.push_back({name, {}, {}, {}, name == "crowd_flow" || name == "hog", {}, {}});
  }
  // Results go to a temporary folder beside the output and are renamed into place at the end.
  if (writing) staged.emplace(options.out_dir, options.force, "run");
  const fs::path out = writing ? staged->path() : fs::path();
  render::FrameSource source(scenario.SourceConfig());
  if (writing && save_frames) fs::create_directories(out / "frames");
  run.gl_renderer = source.gl_description();
  run.width_px = source.intrinsics().width;
  run.height_px = source.intrinsics().height;
  if (writing) {
    WriteFileAtomic(out / "scene.xml", source.world().mjcf());
    WriteFileAtomic(out / "scenario.yaml", options.scenario_yaml);
  }

  run.stage_order = {"sim", "render_rgb", "depth", "segmentation"};
  if (scenario.sensor.NeedsProjectorDepth()) run.stage_order.push_back("projector");
  for (const char* stage : {"sensor_depth", "sensor_color", "cloud", "ground_truth"})
    run.stage_order.push_back(stage);
  for (const auto& m : run.methods) run.stage_order.push_back("perception:" + m.name);
  run.stage_order.push_back("scoring");
  std::vector<double> invalid_count(render::kInvalidReasonCount, 0.0);
  double pixel_count = 0;

  render::SensorFrame frames[2];
  render::TruthImages images;  // the segmentation, for the group methods' Detected measure
  cv::VideoWriter video;       // crowd_flow's pictures, with --save-frames
  bool any_groups = false;
  for (const auto& m : run.methods) any_groups = any_groups || m.groups;
  const scoring::CrowdScoringConfig crowd_scoring = scenario.CrowdScoring();
  for (int i = 0; i < run.frames; ++i) {
    ThrowIfInterrupted();  // SIGINT / SIGTERM: stop between frames
    render::SensorFrame& frame = frames[i % 2];
    const render::SensorFrame* previous = i > 0 ? &frames[(i + 1) % 2] : nullptr;
    sim::TruthFrame truth;
    render::FrameTimings ft;
    source.Next(&frame, &truth, any_groups ? &images : nullptr, &ft);
    run.stage_ms["sim"].push_back(ft.sim_ms);
    run.stage_ms["render_rgb"].push_back(ft.rgb_ms);
    run.stage_ms["depth"].push_back(ft.depth_ms);
    run.stage_ms["segmentation"].push_back(ft.segmentation_ms);
    if (scenario.sensor.NeedsProjectorDepth()) run.stage_ms["projector"].push_back(ft.projector_ms);
    run.stage_ms["sensor_depth"].push_back(ft.sensor_depth_ms);
    run.stage_ms["sensor_color"].push_back(ft.sensor_color_ms);
    run.stage_ms["cloud"].push_back(ft.cloud_ms);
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
      if (run.methods[m].groups)
        run.methods[m].crowd_scores.push_back(
            scoring::ScoreCrowdFrame(truth, images.agent_index, out, crowd_scoring));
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
      // Why each pixel has no depth: the codes (render::InvalidReason) and a picture of them.
      WritePng(dir / (std::string(stem) + "_reason.png"), frame.invalid);
      WritePng(dir / (std::string(stem) + "_invalid.png"), render::ReasonImage(frame.invalid));
      const bool any = !run.methods.empty();
      const perception::PerceptionOutput* out = any ? &run.methods[0].outputs.back() : nullptr;
      const scoring::FrameScore* score = any ? &run.methods[0].scores.back() : nullptr;
      WritePng(dir / (std::string(stem) + "_overlay.png"),
               DrawOverlay(frame, truth, out, score, scenario.scoring));
      WritePng(dir / (std::string(stem) + "_topdown.png"),
               DrawTopDown(scenario, truth, out, score));
      for (const MethodRun& m : run.methods) {
        if (!m.groups || m.name != "crowd_flow") continue;
        const cv::Mat flow_img = DrawFlowOverlay(frame, m.outputs.back());
        const cv::Mat groups_img = DrawGroupsTopDown(scenario, truth, m.outputs.back());
        WritePng(dir / (std::string(stem) + "_flow.png"), flow_img);
        WritePng(dir / (std::string(stem) + "_groups.png"), groups_img);
        // The same two side by side as a video (OpenCV's own MJPEG writer: no codec needed).
        cv::Mat side;
        cv::resize(groups_img, side, {groups_img.cols * flow_img.rows / groups_img.rows, flow_img.rows});
        cv::Mat both;
        cv::hconcat(flow_img, side, both);
        if (!video.isOpened()) {
          const fs::path path = dir.parent_path() / "crowd_flow.avi";
          video.open(path.string(), cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                     scenario.frame_rate_hz, both.size());
          CB_CHECK(video.isOpened(), "cannot write " << path.string());
        }
        video.write(both);
        break;
      }
    }
    run.truth.push_back(std::move(truth));
    if (options.progress) Progress(i + 1, run.frames, wall.ElapsedMs() / 1000.0);
  }
  video.release();
  run.group_events = source.world().crowd().group_events();
  std::vector<scoring::ChangeEvent> true_changes;
  for (const crowds::GroupEvent& e : run.group_events)
    true_changes.push_back({e.type == crowds::GroupEvent::Type::kSplit, e.time_s});
  for (auto& m : run.methods) {
    m.summary = scoring::Summarise(m.scores);
    if (!m.groups) continue;
    m.crowd_summary = scoring::SummariseCrowd(m.crowd_scores);
    std::vector<scoring::ChangeEvent> reported;
    for (const auto& out : m.outputs)
      for (const auto& c : out.group_changes) reported.push_back({c.type == "split", c.t_s});
    m.crowd_summary.changes = scoring::ScoreChanges(true_changes, reported);
  }
  for (int r = 0; r < render::kInvalidReasonCount; ++r)
    if (r != 0)
      run.invalid_fraction[render::InvalidReasonName(static_cast<render::InvalidReason>(r))] =
          pixel_count > 0 ? invalid_count[r] / pixel_count : 0.0;
  run.wall_s = wall.ElapsedMs() / 1000.0;
  if (writing) {
    ThrowIfInterrupted();
    WriteFileAtomic(out / "frames.csv", FramesCsv(run));
    WriteFileAtomic(out / "truth.csv", TruthCsv(run));
    WriteFileAtomic(out / "group_events.csv", GroupEventsCsv(run));
    WriteFileAtomic(out / "crowd.csv", CrowdCsv(run));
    WriteFileAtomic(out / "detections.csv", DetectionsCsv(run));
    WriteFileAtomic(out / "timings.csv", TimingsCsv(run));
    const bool any = !run.methods.empty();
    WritePng(out / "topdown.png",
             DrawTopDownRun(scenario, run.truth, any ? &run.methods[0].outputs : nullptr,
                            any ? &run.methods[0].scores : nullptr));
    WriteFileAtomic(out / "report.json", ReportJson(run));
    ThrowIfInterrupted();
    staged->Commit();
  }
  return run;
}

}  // namespace

}  // namespace crowdbench::apps

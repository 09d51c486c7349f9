#include "apps/step_sweep.h"

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "apps/pictures.h"
#include "common/error.h"
#include "common/files.h"
#include "common/interrupt.h"
#include "common/format.h"
#include "common/stats.h"
#include "common/stopwatch.h"
#include "perception/crowd_flow/flow_method.h"
#include "render/frame_source.h"

namespace crowdbench::apps {

namespace crowd_flow = perception::crowd_flow;

StepSweepResult RunStepSweep(const Scenario& scenario, const std::vector<int>& steps, int frames,
                             bool progress) {
  CB_CHECK(!steps.empty(), "step-sweep: no steps");
  StepSweepResult result;
  result.scenario = scenario.name;
  const crowd_flow::CrowdFlowConfig& config =
      scenario.method_configs.Get<crowd_flow::CrowdFlowConfig>(crowd_flow::kMethodName);
  result.flow = config.flow == crowd_flow::FlowAlgorithm::kDis ? "dis" : "farneback";
  result.frames = frames > 0 ? frames : scenario.frame_count();
  std::vector<std::unique_ptr<crowd_flow::CrowdFlowMethod>> methods;
  for (int step : steps) {
    crowd_flow::CrowdFlowConfig c = config;
    c.step_px = step;
    methods.push_back(std::make_unique<crowd_flow::CrowdFlowMethod>(c));
  }
  render::FrameSource source(scenario.SourceConfig());
  const scoring::CrowdScoringConfig sc = scenario.CrowdScoring();
  std::vector<std::vector<scoring::CrowdFrameScore>> scores(steps.size());
  std::vector<std::vector<double>> ms(steps.size()), vectors(steps.size());
  render::SensorFrame frame_buffers[2];
  render::TruthImages images;
  Stopwatch wall;
  for (int i = 0; i < result.frames; ++i) {
    ThrowIfInterrupted();
    render::SensorFrame& frame = frame_buffers[i % 2];
    const render::SensorFrame* previous = i > 0 ? &frame_buffers[(i + 1) % 2] : nullptr;
    sim::TruthFrame truth;
    source.Next(&frame, &truth, &images, nullptr);
    for (size_t k = 0; k < methods.size(); ++k) {
      Stopwatch sw;
      const perception::PerceptionOutput out = methods[k]->Process(frame, previous);
      ms[k].push_back(sw.ElapsedMs());
      const auto* own = out.Extension<crowd_flow::CrowdFlowOutput>();
      vectors[k].push_back(own ? own->flow.size() : 0);
      scores[k].push_back(scoring::ScoreCrowdFrame(truth, images.agent_index, out, sc));
    }
    if (progress) {
      std::fprintf(stderr, "\rstep-sweep: %d/%d frames  %.1f s ", i + 1, result.frames,
                   wall.ElapsedMs() / 1000);
      if (i + 1 == result.frames) std::fprintf(stderr, "\n");
    }
  }
  for (size_t k = 0; k < steps.size(); ++k) {
    // Frame 0 has no previous image: its time is not the method's.
    std::vector<double> t(ms[k].begin() + (ms[k].size() > 1), ms[k].end());
    result.rows.push_back({steps[k], scoring::SummariseCrowd(scores[k], sc), Median(t),
                           Median(vectors[k])});
  }
  return result;
}

std::string StepSweepTable(const StepSweepResult& r) {
  std::ostringstream o;
  o << Format("crowd_flow step sweep: %s, %d frames, %s flow\n", r.scenario.c_str(), r.frames,
              r.flow.c_str());
  o << Format("%8s %9s %9s %9s %9s %12s %10s\n", "step_px", "vectors", "detected", "covered",
              "r", "false_cov", "median_ms");
  for (const StepSweepRow& row : r.rows)
    o << Format("%8d %9.0f %8.1f%% %8.1f%% %9.3f %11.1f%% %10.2f\n", row.step_px, row.vectors,
                100 * row.summary.all.detected_share, 100 * row.summary.all.covered_share,
                row.summary.covered_vs_truth_r, 100 * row.summary.false_coverage, row.median_ms);
  return o.str();
}

std::string StepSweepCsv(const StepSweepResult& r) {
  std::ostringstream o;
  o << "step_px,vectors,detected_share,covered_share,covered_vs_truth_r,false_coverage,median_ms\n";
  for (const StepSweepRow& row : r.rows)
    o << Format("%d,%.0f,%.5f,%.5f,%.5f,%.5f,%.3f\n", row.step_px, row.vectors,
                row.summary.all.detected_share, row.summary.all.covered_share,
                row.summary.covered_vs_truth_r, row.summary.false_coverage, row.median_ms);
  return o.str();
}

namespace {

// Detected and Covered (left axis, %) and time (right axis, ms) against the step.
cv::Mat SweepPlot(const StepSweepResult& r) {
  cv::Mat img(420, 640, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Rect area(70, 40, 500, 300);
  const cv::Scalar ink(40, 40, 40), det(200, 90, 20), cov(40, 160, 40), time(20, 120, 230);
  int max_step = 1;
  double max_ms = 1;
  for (const auto& row : r.rows) max_step = std::max(max_step, row.step_px), max_ms = std::max(max_ms, row.median_ms);
  max_ms = std::ceil(max_ms / 10) * 10;
  auto P = [&](double step, double frac) {
    return cv::Point(area.x + static_cast<int>(area.width * step / max_step),
                     area.y + area.height - static_cast<int>(area.height * frac));
  };
  cv::rectangle(img, area, ink, 1);
  for (int k = 0; k <= 4; ++k) {
    cv::putText(img, Format("%d%%", 25 * k), P(0, k / 4.0) + cv::Point(-40, 4),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
    cv::putText(img, Format("%.0f", max_ms * k / 4), P(max_step, k / 4.0) + cv::Point(8, 4),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, time, 1, cv::LINE_AA);
  }
  for (const auto& row : r.rows)
    cv::putText(img, std::to_string(row.step_px), P(row.step_px, 0) + cv::Point(-5, 18),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
  auto series = [&](auto value, const cv::Scalar& c) {
    for (size_t i = 0; i < r.rows.size(); ++i) {
      const cv::Point p = P(r.rows[i].step_px, value(r.rows[i]));
      cv::circle(img, p, 4, c, cv::FILLED, cv::LINE_AA);
      if (i) cv::line(img, P(r.rows[i - 1].step_px, value(r.rows[i - 1])), p, c, 2, cv::LINE_AA);
    }
  };
  series([](const StepSweepRow& w) { return w.summary.all.detected_share; }, det);
  series([](const StepSweepRow& w) { return w.summary.all.covered_share; }, cov);
  series([&](const StepSweepRow& w) { return w.median_ms / max_ms; }, time);
  cv::putText(img, "step (px)", {area.x + area.width / 2 - 30, area.y + area.height + 38},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
  cv::putText(img, "Detected", {80, 395}, cv::FONT_HERSHEY_SIMPLEX, 0.45, det, 1, cv::LINE_AA);
  cv::putText(img, "Covered", {180, 395}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cov, 1, cv::LINE_AA);
  cv::putText(img, "median ms per frame (right axis)", {280, 395}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              time, 1, cv::LINE_AA);
  cv::putText(img, Format("crowd_flow on %s (%s flow)", r.scenario.c_str(), r.flow.c_str()),
              {area.x, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
  return img;
}

}  // namespace

void WriteStepSweep(const StepSweepResult& r, const std::filesystem::path& out_dir, bool force) {
  WriteStaged(out_dir, force, "step-sweep", [&r](const std::filesystem::path& p) {
    WriteFileAtomic(p / "step_sweep.csv", StepSweepCsv(r));
    WriteFileAtomic(p / "step_sweep.txt", StepSweepTable(r));
    WritePng(p / "step_sweep.png", SweepPlot(r));
  });
}

}  // namespace crowdbench::apps

#include "render/frame_source.h"

#include "common/error.h"
#include "common/stopwatch.h"

namespace crowdbench::render {

FrameSource::FrameSource(const FrameSourceConfig& config) : config_(config) {
  CB_CHECK(config_.frame_rate_hz > 0, "frame_rate_hz must be > 0");
  egl_ = std::make_unique<EglContext>();
  world_ = std::make_unique<sim::World>(config_.world);
  renderer_ = std::make_unique<Renderer>(*world_);
  sensor_ = std::make_unique<DepthSensor>(config_.sensor, renderer_->intrinsics());
}

void FrameSource::Next(SensorFrame* frame, sim::TruthFrame* truth, TruthImages* images,
                       FrameTimings* timings) {
  Stopwatch sw;
  if (next_index_ > 0) world_->Advance(1.0 / config_.frame_rate_hz);
  renderer_->UpdateScene(*world_);
  FrameTimings t;
  t.sim_ms = sw.Lap();

  frame->index = next_index_;
  frame->t_s = world_->time_s();
  frame->intrinsics = renderer_->intrinsics();
  frame->X_WC = world_->camera().X_WC();
  renderer_->RenderColorDepth(&frame->bgr, &ideal_depth_);
  const RenderTimings& rt = renderer_->timings();
  t.rgb_ms = rt.rgb_ms;
  t.depth_ms = rt.depth_ms;
  renderer_->RenderSegmentation(*world_, &agent_index_);
  t.segmentation_ms = rt.segmentation_ms;
  sw.Lap();

  sensor_->Apply(ideal_depth_, frame->index, &frame->depth_m, &frame->invalid);
  if (!frame->cloud) frame->cloud.reset(new pcl::PointCloud<pcl::PointXYZRGB>);
  BuildCloud(frame->depth_m, frame->bgr, frame->intrinsics, frame->cloud.get());
  t.sensor_ms = sw.Lap();

  *truth = world_->Truth(frame->index);
  renderer_->AnnotateVisibility(*world_, agent_index_, ideal_depth_, truth,
                                config_.visibility);
  // Visible pixels the sensor measures: an agent beyond the range is seen but not measured.
  for (int r = 0; r < agent_index_.rows; ++r) {
    const int32_t* a = agent_index_.ptr<int32_t>(r);
    const uint8_t* why = frame->invalid.ptr<uint8_t>(r);
    for (int c = 0; c < agent_index_.cols; ++c)
      if (a[c] >= 0 && why[c] == 0) ++truth->agents[a[c]].valid_depth_px;
  }
  t.truth_ms = sw.Lap();
  t.visibility_passes = renderer_->timings().visibility_passes;
  if (images) {
    images->agent_index = agent_index_.clone();
    images->ideal_depth_m = ideal_depth_.clone();
  }
  if (timings) *timings = t;
  ++next_index_;
}

}  // namespace crowdbench::render

#include "render/frame_source.h"

#include "common/error.h"
#include "common/stopwatch.h"

#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

namespace crowdbench::render {

// A thread with a GL context and renderer of its own that renders the segmentation pass of the
// world's current state on request. The world is only read while a job runs.
class SegmentationWorker {
 public:
  explicit SegmentationWorker(sim::World* world) : world_(world) {
    thread_ = std::thread([this] { Loop(); });
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [this] { return ready_; });
    if (error_) std::rethrow_exception(error_);
  }
  ~SegmentationWorker() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  void Start() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_ = true;
    }
    cv_.notify_all();
  }
  /// Waits for the job; `agent_index` receives the result. @return the pass's milliseconds.
  double Wait(cv::Mat* agent_index) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [this] { return !pending_; });
    if (error_) std::rethrow_exception(error_);
    cv::swap(*agent_index, agent_index_);
    return ms_;
  }

 private:
  void Loop() {
    std::unique_ptr<EglContext> egl;
    std::unique_ptr<Renderer> renderer;
    try {
      egl = std::make_unique<EglContext>();
      renderer = std::make_unique<Renderer>(*world_);
    } catch (...) {
      error_ = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ready_ = true;
    }
    cv_.notify_all();
    if (error_) return;
    while (true) {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [this] { return pending_ || stop_; });
      if (stop_) break;
      lock.unlock();
      try {
        Stopwatch sw;
        renderer->UpdateScene(*world_);
        renderer->RenderSegmentation(*world_, &agent_index_);
        ms_ = sw.ElapsedMs();
      } catch (...) {
        error_ = std::current_exception();
      }
      lock.lock();
      pending_ = false;
      lock.unlock();
      cv_.notify_all();
    }
    renderer.reset();
    egl.reset();
  }

  sim::World* world_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool ready_ = false, pending_ = false, stop_ = false;
  std::exception_ptr error_;
  cv::Mat agent_index_;
  double ms_ = 0;
};

FrameSource::FrameSource(const FrameSourceConfig& config) : config_(config) {
  CB_CHECK(config_.frame_rate_hz > 0, "frame_rate_hz must be > 0");
  egl_ = std::make_unique<EglContext>();
  world_ = std::make_unique<sim::World>(config_.world);
  renderer_ = std::make_unique<Renderer>(*world_);
  sensor_ = std::make_unique<DepthSensor>(config_.sensor, renderer_->intrinsics());
  if (config_.threaded_segmentation)
    segmentation_ = std::make_unique<SegmentationWorker>(world_.get());
}

FrameSource::~FrameSource() = default;

void FrameSource::Next(SensorFrame* frame, sim::TruthFrame* truth, TruthImages* images,
                       FrameTimings* timings) {
  Stopwatch sw;
  if (next_index_ > 0) world_->Advance(1.0 / config_.frame_rate_hz);
  if (segmentation_) segmentation_->Start();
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
  if (!segmentation_) {
    renderer_->RenderSegmentation(*world_, &agent_index_);
    t.segmentation_ms = rt.segmentation_ms;
  }
  sw.Lap();

  sensor_->Apply(ideal_depth_, frame->index, &frame->depth_m, &frame->invalid);
  if (!frame->cloud) frame->cloud.reset(new pcl::PointCloud<pcl::PointXYZRGB>);
  BuildCloud(frame->depth_m, frame->bgr, frame->intrinsics, frame->cloud.get());
  t.sensor_ms = sw.Lap();
  if (segmentation_) {
    t.segmentation_ms = segmentation_->Wait(&agent_index_);
    t.segmentation_wait_ms = sw.Lap();
  }

  *truth = world_->Truth(frame->index);
  renderer_->AnnotateVisibility(*world_, agent_index_, truth, config_.visibility);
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

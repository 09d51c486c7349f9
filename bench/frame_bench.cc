// Frame generation cost: the bench's full frame (crowd step, RGB, depth, segmentation, sensor
// model, cloud) beside a bare MuJoCo render loop of the same model, in the same process.
//
//   ./build/bench/frame_bench [--benchmark_min_time=3] [--benchmark_repetitions=5]
//
// Scene: configs/crowd50.yaml (50 pedestrians in view, 640×480 Kinect v1). "frames/s" is the
// items_per_second counter. LP_NUM_THREADS sets llvmpipe's rasteriser threads.
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include "apps/scenario.h"
#include "render/egl_context.h"
#include "render/frame_source.h"

namespace cb = crowdbench;

namespace {

cb::apps::Scenario Crowd(int agents) {
  cb::apps::Scenario s = cb::apps::LoadScenarioFile(CROWDBENCH_SOURCE_DIR "/configs/crowd50.yaml");
  s.spawner.count = agents;
  s.world.agents = cb::crowds::SpawnAgents(s.spawner, cb::StreamSeed(s.seed, "spawner"));
  return s;
}

cb::render::FrameSourceConfig SourceConfig(const cb::apps::Scenario& s, bool visibility) {
  cb::render::FrameSourceConfig c = s.SourceConfig();
  c.visibility = visibility;
  return c;
}

// Full frame generation; optionally with the ground-truth visibility passes.
void BM_FrameGeneration(benchmark::State& state) {
  const auto scenario = Crowd(static_cast<int>(state.range(0)));
  cb::render::FrameSource source(SourceConfig(scenario, state.range(1) != 0));
  cb::render::SensorFrame frame;
  cb::sim::TruthFrame truth;
  cb::render::FrameTimings t, sum;
  for (int i = 0; i < 3; ++i) source.Next(&frame, &truth, nullptr, &t);  // warm-up
  for (auto _ : state) {
    source.Next(&frame, &truth, nullptr, &t);
    sum.sim_ms += t.sim_ms, sum.rgb_ms += t.rgb_ms, sum.depth_ms += t.depth_ms;
    sum.segmentation_ms += t.segmentation_ms, sum.sensor_ms += t.sensor_ms;
    sum.truth_ms += t.truth_ms;
  }
  const double n = static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations());
  state.counters["sim_ms"] = sum.sim_ms / n;
  state.counters["rgb_ms"] = sum.rgb_ms / n;
  state.counters["depth_ms"] = sum.depth_ms / n;
  state.counters["seg_ms"] = sum.segmentation_ms / n;
  state.counters["sensor_ms"] = sum.sensor_ms / n;
  state.counters["truth_ms"] = sum.truth_ms / n;
  state.SetLabel(source.gl_description());
}
BENCHMARK(BM_FrameGeneration)
    ->ArgsProduct({{10, 50, 100}, {0}})
    ->Args({50, 1})  // with the ground-truth silhouette passes
    ->ArgNames({"agents", "visibility"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The reference: mjv_updateScene + mjr_render + mjr_readPixels (RGB + depth) of the same model,
// agents standing still, nothing else.
void BM_BareMujocoLoop(benchmark::State& state) {
  const auto scenario = Crowd(static_cast<int>(state.range(0)));
  cb::render::EglContext egl;
  cb::sim::World world(scenario.world);
  mjvScene scn;
  mjrContext con;
  mjvCamera cam;
  mjvOption opt;
  mjv_defaultScene(&scn);
  mjr_defaultContext(&con);
  mjv_defaultCamera(&cam);
  mjv_defaultOption(&opt);
  mjv_makeScene(world.model(), &scn, 20000);
  mjr_makeContext(world.model(), &con, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &con);
  scn.flags[mjRND_SKYBOX] = 0;
  cam.type = mjCAMERA_FIXED;
  cam.fixedcamid = world.camera_id();
  const mjrRect viewport{0, 0, world.camera().width_px, world.camera().height_px};
  std::vector<unsigned char> rgb(3 * viewport.width * viewport.height);
  std::vector<float> depth(viewport.width * viewport.height);
  for (auto _ : state) {
    mjv_updateScene(world.model(), world.data(), &opt, nullptr, &cam, mjCAT_ALL, &scn);
    mjr_render(viewport, &scn, &con);
    mjr_readPixels(rgb.data(), depth.data(), viewport, &con);
  }
  state.SetItemsProcessed(state.iterations());
  mjr_freeContext(&con);
  mjv_freeScene(&scn);
}
BENCHMARK(BM_BareMujocoLoop)
    ->Arg(10)->Arg(50)->Arg(100)
    ->ArgNames({"agents"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The sensor models alone (depth + colour) on the inputs of a real frame of the default
// scenario: v1 at 640×480 (with the projector's depth and the IR reflectance), v2 at 512×424.
void BM_SensorModel(benchmark::State& state) {
  const bool v2 = state.range(0) == 2;
  cb::apps::Scenario s = cb::apps::DefaultScenario();
  if (v2) {
    s.sensor.model = cb::render::DepthModel::kKinectV2;
    s.world.camera.width_px = 512;
    s.world.camera.height_px = 424;
    s.world.camera.fovy_deg = 60.22;
  }
  cb::render::FrameSource source(SourceConfig(s, false));
  cb::render::SensorFrame frame;
  cb::sim::TruthFrame truth;
  cb::render::TruthImages images;
  for (int i = 0; i < 20; ++i) source.Next(&frame, &truth, &images, nullptr);  // people in view
  cb::render::DepthSensor sensor(s.sensor, source.intrinsics());
  cb::render::SensorInputs in;
  in.ideal_depth_m = &images.ideal_depth_m;
  in.projector_depth_m = images.projector_depth_m.empty() ? nullptr : &images.projector_depth_m;
  in.ir_reflectance = images.ir_reflectance.empty() ? nullptr : &images.ir_reflectance;
  cv::Mat depth, reason, bgr;
  int index = 0;
  for (auto _ : state) {
    sensor.Apply(in, index, &depth, &reason);
    frame.bgr.copyTo(bgr);
    sensor.ApplyColor(&bgr, index++);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SensorModel)->Arg(1)->Arg(2)->ArgNames({"kinect"})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

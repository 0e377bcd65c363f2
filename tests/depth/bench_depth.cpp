// Speed of the surface stage (issue 4: "surface stage per Kinect v2 frame (512x424) <= 8 ms on
// this 2-core machine"). One front frame of eval_tilted_box (a wall, a box with a grazing face:
// filtering, thousands of holes, discontinuities) rendered once; the whole stage (filter, fill,
// mesh, world; fusion off) and each step alone. Real time: the steps run on OpenCV's thread pool.
// BM_SurfaceStageKinectV2/1 runs on one thread (cv::setNumThreads(1)): the work itself.
#include <benchmark/benchmark.h>

#include <memory>
#include <opencv2/core/utility.hpp>

#include "depth/depth_filter.hpp"
#include "depth/depth_mesher.hpp"
#include "depth/hole_filler.hpp"
#include "depth/surface_fusion.hpp"
#include "depth/surface_stage.hpp"
#include "sim/scene.hpp"
#include "sim/virtual_rig.hpp"

namespace {

struct Setup {
  air::RigCalibration rig;
  std::vector<air::RgbdFrame> frames;  // consecutive frames: fresh noise and dropouts each
  std::shared_ptr<const air::DepthRays> rays;

  Setup() {
    air::sim::VirtualRig virtual_rig(air::sim::loadScene("eval_tilted_box"), 7);
    rig = virtual_rig.truth();
    for (int k = 0; k < 8; ++k) frames.push_back(*virtual_rig.front().grab());
    rays = std::make_shared<const air::DepthRays>(rig.front.depth);
  }
};

const Setup& setup() {
  static const Setup s;
  return s;
}

void BM_SurfaceStageKinectV2(benchmark::State& state) {
  const Setup& s = setup();
  const int threads = cv::getNumThreads();
  if (state.range(0) > 0) cv::setNumThreads(static_cast<int>(state.range(0)));
  air::SurfaceStage stage(s.rig);  // defaults: filter, fill, mesh step 1, fusion off
  std::size_t k = 0;
  double filter = 0, fill = 0, mesh = 0;
  for (auto _ : state) {
    air::RgbdFrame frame = s.frames[k % s.frames.size()];
    frame.depth_time = static_cast<air::Timestamp>(k) * 33'333'333;
    const air::SurfaceResult result = stage.process(frame, air::PanTilt{0.0, 0.0});
    benchmark::DoNotOptimize(result.mesh.triangles.data());
    filter += result.timings.filter_ms;
    fill += result.timings.fill_ms;
    mesh += result.timings.mesh_ms;
    ++k;
  }
  cv::setNumThreads(threads);
  state.counters["filter_ms"] = filter / static_cast<double>(k);
  state.counters["fill_ms"] = fill / static_cast<double>(k);
  state.counters["mesh_ms"] = mesh / static_cast<double>(k);
}
BENCHMARK(BM_SurfaceStageKinectV2)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_DepthFilter(benchmark::State& state) {
  const Setup& s = setup();
  air::DepthFilter filter;
  std::size_t k = 0;
  for (auto _ : state) {
    cv::Mat out = filter.apply(s.frames[k++ % s.frames.size()].depth);
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_DepthFilter)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_HoleFill(benchmark::State& state) {
  const Setup& s = setup();
  air::DepthFilter filter;
  const cv::Mat filtered = filter.apply(s.frames[0].depth);
  air::HoleFiller filler(s.rays);
  for (auto _ : state) {
    air::HoleFillResult out = filler.fill(filtered);
    benchmark::DoNotOptimize(out.depth.data);
  }
}
BENCHMARK(BM_HoleFill)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MeshAndWorld(benchmark::State& state) {
  const Setup& s = setup();
  air::DepthFilter filter;
  const air::HoleFillResult filled = air::HoleFiller(s.rays).fill(filter.apply(s.frames[0].depth));
  air::MeshOptions options;
  options.step = static_cast<int>(state.range(0));
  air::DepthMesher mesher(s.rays, options);
  const Eigen::Isometry3d world_from_front = s.rig.worldFromFront(0.0, 0.0);
  air::SurfaceMesh mesh;
  for (auto _ : state) {
    mesher.mesh(filled.depth, filled.filled, world_from_front, mesh);
    benchmark::DoNotOptimize(mesh.triangles.data());
  }
  state.counters["triangles"] = static_cast<double>(mesh.triangles.size());
}
BENCHMARK(BM_MeshAndWorld)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Fusion (switchable, not in the 8 ms budget): 8 keyframes from pan angles -20..+15 degrees,
// fused into the view at pan 0.
void BM_Fusion(benchmark::State& state) {
  const Setup& s = setup();
  air::SurfaceFusion fusion(s.rays);
  air::DepthFilter filter;
  const cv::Mat filtered = filter.apply(s.frames[0].depth);
  for (int b = 0; b < 8; ++b) {
    const double pan = (-20.0 + 5.0 * b) * 3.14159265358979323846 / 180.0;
    fusion.insert(filtered, s.rig.worldFromFront(pan, 0.0), air::PanTilt{pan, 0.0},
                  static_cast<air::Timestamp>(b) * 1'000'000);
  }
  const air::HoleFillResult filled = air::HoleFiller(s.rays).fill(filtered);
  const cv::Mat measured = filtered > 0.0f;
  for (auto _ : state) {
    cv::Mat depth = filled.depth.clone();
    cv::Mat mask = filled.filled.clone();
    cv::Mat fused;
    const air::FusionStats stats =
        fusion.fuse(s.rig.worldFromFront(0.0, 0.0), 10'000'000, depth, mask, measured, fused);
    benchmark::DoNotOptimize(stats.pixels_fused);
  }
}
BENCHMARK(BM_Fusion)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

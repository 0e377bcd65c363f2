// Speed of the virtual rig's sensors in the living-room demo scene (design.md §6 targets: one
// 512x424 Kinect v2 depth frame within 10 ms, one 1920x1080 colour frame with projector light
// within 80 ms, on the project's 2-core machine). Report medians:
//   scripts/run-benchmarks build/default   (or --benchmark_repetitions=5 directly)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "sim/color_renderer.hpp"
#include "sim/depth_renderer.hpp"
#include "sim/projector_light.hpp"
#include "sim/virtual_rig.hpp"
#include "sim/world.hpp"

namespace air::sim {
namespace {

// A non-trivial projected image: a chessboard of 80 px squares with a colour ramp and a circle,
// as a structured-light pattern or content would be.
cv::Mat projectedPattern(const cv::Size& size) {
  cv::Mat image(size, CV_8UC3);
  for (int v = 0; v < size.height; ++v)
    for (int u = 0; u < size.width; ++u) {
      const bool white = ((u / 80) + (v / 80)) % 2 == 0;
      image.at<cv::Vec3b>(v, u) =
          white ? cv::Vec3b(static_cast<std::uint8_t>(255 * u / size.width), 255,
                            static_cast<std::uint8_t>(255 * v / size.height))
                : cv::Vec3b(20, 20, 20);
    }
  cv::circle(image, {size.width / 2, size.height / 2}, size.height / 4, cv::Scalar(0, 0, 255), -1);
  return image;
}

struct LivingRoom {
  LivingRoom() : rig(loadScene("living_room"), 1) {
    light =
        std::make_unique<ProjectorLight>(rig.truth().projector, projectorLightConfig(rig.scene()));
    light->setImage(projectedPattern(rig.projector().resolution()));
    const PanTilt at = rig.servoPosition();
    light->setPose(rig.truth().motors.worldFromFront(at) * rig.truth().front_from_projector);
  }
  VirtualRig rig;
  std::unique_ptr<ProjectorLight> light;
};

LivingRoom& room() {
  static LivingRoom r;
  return r;
}

void BM_KinectV2DepthFrame(benchmark::State& state) {
  LivingRoom& r = room();
  const DepthRenderer renderer(DepthSensorModel::kinectV2(), r.rig.truth().front.depth);
  const Eigen::Isometry3d pose = r.rig.trueWorldFromFront();
  std::uint64_t frame = 0;
  for (auto _ : state) {
    cv::Mat depth = renderer.render(r.rig.world(), pose, NoiseStream(1, 1, frame++));
    benchmark::DoNotOptimize(depth.data);
  }
  state.counters["pixels"] = r.rig.truth().front.depth.width * r.rig.truth().front.depth.height;
}
BENCHMARK(BM_KinectV2DepthFrame)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_ColorFrame1080pWithProjector(benchmark::State& state) {
  LivingRoom& r = room();
  const ColorRenderer renderer(r.rig.truth().front.color);
  const Eigen::Isometry3d pose =
      r.rig.trueWorldFromFront() * r.rig.truth().front.color_from_depth.inverse();
  ColorRenderOptions options;
  options.ambient = r.rig.scene().ambient;
  options.noise_sigma = r.rig.scene().color_noise;
  std::uint64_t frame = 0;
  for (auto _ : state) {
    const NoiseStream noise(1, 2, frame++);
    cv::Mat color = renderer.render(r.rig.world(), pose, r.light.get(), options, &noise);
    benchmark::DoNotOptimize(color.data);
  }
}
BENCHMARK(BM_ColorFrame1080pWithProjector)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// The same frame without projector light: what the light transport costs on top.
void BM_ColorFrame1080pAmbientOnly(benchmark::State& state) {
  LivingRoom& r = room();
  const ColorRenderer renderer(r.rig.truth().front.color);
  const Eigen::Isometry3d pose =
      r.rig.trueWorldFromFront() * r.rig.truth().front.color_from_depth.inverse();
  ColorRenderOptions options;
  options.ambient = r.rig.scene().ambient;
  options.noise_sigma = r.rig.scene().color_noise;
  std::uint64_t frame = 0;
  for (auto _ : state) {
    const NoiseStream noise(1, 2, frame++);
    cv::Mat color = renderer.render(r.rig.world(), pose, nullptr, options, &noise);
    benchmark::DoNotOptimize(color.data);
  }
}
BENCHMARK(BM_ColorFrame1080pAmbientOnly)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// The ray casting alone (World::intersect, albedo included) for the 1080p camera's rays, one
// thread, in the colour renderer's chunks: the floor under the colour frame's cost.
void BM_WorldIntersect1080pOneThread(benchmark::State& state) {
  LivingRoom& r = room();
  const SensorRays rays(r.rig.truth().front.color);
  const PinholeCamera& cam = rays.camera();
  const Eigen::Isometry3d pose =
      r.rig.trueWorldFromFront() * r.rig.truth().front.color_from_depth.inverse();
  std::vector<Ray> batch(4096);
  std::vector<Hit> hits(4096);
  const std::size_t n = static_cast<std::size_t>(cam.width) * static_cast<std::size_t>(cam.height);
  for (auto _ : state) {
    for (std::size_t begin = 0; begin < n; begin += batch.size()) {
      const std::size_t count = std::min(batch.size(), n - begin);
      for (std::size_t k = 0; k < count; ++k) {
        const std::size_t i = begin + k;
        Ray& ray = batch[k];
        ray.origin = pose.translation().cast<float>();
        ray.direction = pose.linear().cast<float>() *
                        rays.direction(static_cast<int>(i % static_cast<std::size_t>(cam.width)),
                                       static_cast<int>(i / static_cast<std::size_t>(cam.width)));
        ray.spread = rays.pixelSpread();
      }
      r.rig.world().intersect(batch.data(), hits.data(), count);
    }
    benchmark::DoNotOptimize(hits.data());
  }
}
BENCHMARK(BM_WorldIntersect1080pOneThread)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// Per-camera set-up: the viewing ray of every pixel through the lens distortion (once per camera).
void BM_SensorRays1080p(benchmark::State& state) {
  LivingRoom& r = room();
  for (auto _ : state) {
    SensorRays rays(r.rig.truth().front.color);
    benchmark::DoNotOptimize(&rays);
  }
}
BENCHMARK(BM_SensorRays1080p)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// Showing an image: linearise and blur it once (what show() costs).
void BM_ProjectorShow(benchmark::State& state) {
  LivingRoom& r = room();
  const cv::Mat pattern = projectedPattern(r.rig.projector().resolution());
  ProjectorLight light(r.rig.truth().projector, projectorLightConfig(r.rig.scene()));
  for (auto _ : state) light.setImage(pattern);
}
BENCHMARK(BM_ProjectorShow)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// A whole front grab on the rig: clock, world (the walking person), depth and colour.
void BM_VirtualRigFrontGrab(benchmark::State& state) {
  LivingRoom& r = room();
  r.rig.projector().show(projectedPattern(r.rig.projector().resolution()), r.rig.now());
  for (auto _ : state) {
    auto frame = r.rig.front().grab();
    benchmark::DoNotOptimize(frame->depth.data);
  }
}
BENCHMARK(BM_VirtualRigFrontGrab)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_VirtualRigRearGrab(benchmark::State& state) {
  LivingRoom& r = room();
  for (auto _ : state) {
    auto frame = r.rig.rear().grab();
    benchmark::DoNotOptimize(frame->depth.data);
  }
}
BENCHMARK(BM_VirtualRigRearGrab)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace
}  // namespace air::sim

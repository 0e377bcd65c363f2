// Ray casting through the Embree world on the living-room scene: the front camera's primary rays
// at depth (512x424) and color (1920x1080) resolution, shadow rays, and per-frame world updates.
// The brief's targets (2 cores): 512x424 well under 6 ms, 1920x1080 under 40 ms.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <vector>

#include "sim/scene.hpp"
#include "sim/world.hpp"

namespace {

using namespace air::sim;

const SceneDescription& livingRoom() {
  static const SceneDescription scene = [] {
    if (std::getenv("AIR_RESOURCE_DIR") == nullptr)
      setenv("AIR_RESOURCE_DIR", AIR_RESOURCE_DIR_FOR_TESTS, 0);
    return loadScene("living_room");
  }();
  return scene;
}

std::vector<Ray> cameraRays(const air::PinholeCamera& cam) {
  std::vector<Ray> rays(static_cast<std::size_t>(cam.width) * static_cast<std::size_t>(cam.height));
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      Ray& r = rays[static_cast<std::size_t>(v) * static_cast<std::size_t>(cam.width) +
                    static_cast<std::size_t>(u)];
      r.direction = cam.rayThrough(Eigen::Vector2d(u, v)).cast<float>();
      r.spread = static_cast<float>(1.0 / cam.fx);
    }
  return rays;
}

void castCamera(benchmark::State& state, const air::PinholeCamera& cam) {
  const World world(livingRoom());
  const std::vector<Ray> rays = cameraRays(cam);
  std::vector<Hit> hits(rays.size());
  for (auto _ : state) {
    world.intersect(rays.data(), hits.data(), rays.size());
    benchmark::DoNotOptimize(hits.data());
  }
  state.counters["rays"] = static_cast<double>(rays.size());
  state.counters["Mrays/s"] = benchmark::Counter(static_cast<double>(rays.size()) * 1e-6,
                                                 benchmark::Counter::kIsIterationInvariantRate);
}

void BM_FrontDepthRays(benchmark::State& state) {
  castCamera(state, livingRoom().truth.front.depth);
}
void BM_FrontColorRays(benchmark::State& state) {
  castCamera(state, livingRoom().truth.front.color);
}
void BM_RearDepthRays(benchmark::State& state) {
  castCamera(state, livingRoom().truth.rear.depth);
}

void BM_ShadowRays512x424(benchmark::State& state) {
  const World world(livingRoom());
  std::vector<Ray> rays = cameraRays(livingRoom().truth.front.depth);
  std::vector<Hit> hits(rays.size());
  world.intersect(rays.data(), hits.data(), rays.size());
  // From each hit back towards a projector 6 cm above the camera (light transport's shadow test).
  const Eigen::Vector3f projector(0.0f, -0.06f, 0.0f);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const Eigen::Vector3f p = hits[i].valid ? hits[i].point : Eigen::Vector3f(0, 0, 3);
    rays[i].origin = p;
    rays[i].direction = projector - p;
    rays[i].tnear = 1e-3f;
    rays[i].tfar = 0.999f;
  }
  std::vector<std::uint8_t> blocked(rays.size());
  for (auto _ : state) {
    world.occluded(rays.data(), blocked.data(), rays.size());
    benchmark::DoNotOptimize(blocked.data());
  }
  state.counters["Mrays/s"] = benchmark::Counter(static_cast<double>(rays.size()) * 1e-6,
                                                 benchmark::Counter::kIsIterationInvariantRate);
}

void BM_SetTime(benchmark::State& state) {
  // Moves the walking person (refit of its geometry and the top-level BVH).
  World world(livingRoom());
  double t = 0.0;
  for (auto _ : state) {
    t += 1.0 / 30.0;
    world.setTime(t);
  }
}

void BM_BuildWorld(benchmark::State& state) {
  for (auto _ : state) {
    World world(livingRoom());
    benchmark::DoNotOptimize(world.triangleCount());
  }
}

}  // namespace

BENCHMARK(BM_FrontDepthRays)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FrontColorRays)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RearDepthRays)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ShadowRays512x424)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SetTime)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_BuildWorld)->Unit(benchmark::kMillisecond)->UseRealTime();

// The content of one frame (design.md §5, pass 1's input): what building it costs per frame for
// each kind, and what loading the shipped assets costs once.
#include <benchmark/benchmark.h>

#include "content/checker_content.hpp"
#include "content/layout_scene.hpp"
#include "content/make_content.hpp"
#include "content/panorama_content.hpp"
#include "content/pipe_layout.hpp"
#include "content_files/content_loader.hpp"

namespace {

using namespace air;

const std::string kRes = AIR_RESOURCE_DIR_FOR_TESTS;

// Per frame: the checkerboard follows the screen (9 x 6 inner corners).
void BM_CheckerPerFrame(benchmark::State& state) {
  const VirtualScreen screen;
  for (auto _ : state) benchmark::DoNotOptimize(makeCheckerContent(screen));
}
BENCHMARK(BM_CheckerPerFrame)->Unit(benchmark::kMicrosecond);

// Per frame: the panorama sphere (default 128 x 64 segments) re-centred on the eye.
void BM_PanoramaSpherePerFrame(benchmark::State& state) {
  const PanoramaContent pano(cv::Mat(1024, 2048, CV_8UC3, cv::Scalar::all(100)));
  PanoramaOptions o;
  o.longitude_segments = static_cast<int>(state.range(0));
  o.latitude_segments = static_cast<int>(state.range(0) / 2);
  double x = 0.0;
  for (auto _ : state) {
    x += 1e-3;
    benchmark::DoNotOptimize(pano.scene(Eigen::Vector3d(x, 0, 0), Eigen::Vector3d(0, -1, 0), o));
  }
}
BENCHMARK(BM_PanoramaSpherePerFrame)->Arg(64)->Arg(128)->Arg(256)->Unit(benchmark::kMicrosecond);

// Per frame: makeContent for the pipes copies the loaded layout's scene.
void BM_PipesPerFrame(benchmark::State& state) {
  const ContentAssets assets = loadContentAssets(ContentKind::Pipes, "", kRes);
  const ContentOptions options;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        makeContent(ContentKind::Pipes, assets, options, Eigen::Vector3d::Zero(), VirtualScreen{}));
}
BENCHMARK(BM_PipesPerFrame)->Unit(benchmark::kMicrosecond);

// Once: sweeping the demo layout's three pipes (no file reading).
void BM_SweepDemoPipes(benchmark::State& state) {
  const PipeLayout layout = loadPipeLayout(kRes + "/content/pipes_demo.yaml");
  for (auto _ : state)
    for (const PipeSpec& p : layout.pipes) benchmark::DoNotOptimize(makePipeMesh(p));
}
BENCHMARK(BM_SweepDemoPipes)->Unit(benchmark::kMicrosecond);

// Once: the whole demo layout from its YAML, including the OBJ through VTK.
void BM_LoadDemoLayout(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(loadLayoutScene(kRes + "/content/pipes_demo.yaml"));
}
BENCHMARK(BM_LoadDemoLayout)->Unit(benchmark::kMillisecond);

// Once: decoding the 2048 x 1024 demo panorama JPEG.
void BM_LoadDemoPanorama(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(PanoramaContent::load(kRes + "/content/demo_panorama.jpg"));
}
BENCHMARK(BM_LoadDemoPanorama)->Unit(benchmark::kMillisecond);

}  // namespace

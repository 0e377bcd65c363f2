// Distortion correction at 1920x1080 (issue 4): the CPU reference (target: median <= 60 ms on
// 2 cores) and the OpenGL renderer (reported; llvmpipe under `xvfb-run -a`). Input: a Kinect v2
// depth-grid mesh of a wall with a box (512 x 424 grid, ~430k triangles), a chessboard quad on the
// virtual screen, pass 1 at 1920x1080, a projector with lens shift and distortion, pre-distortion
// on. Run: xvfb-run -a build/<dir>/tests/bench/air_bench_projection --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <memory>

#include "gl_test_context.hpp"
#include "projection/cpu_correction_renderer.hpp"
#include "projection/gl_correction_renderer.hpp"
#include "projection/projector_footprint.hpp"
#include "projection/virtual_screen_fit.hpp"
#include "projection_scenes.hpp"

namespace {

using namespace air;

struct Inputs {
  SurfaceMesh surface;
  ContentScene content;
  CorrectionInputs in;

  Inputs() {
    surface = test::kinectGridMesh(test::WallWithBox(), Eigen::Isometry3d::Identity());
    const PinholeCamera projector = test::testProjector(1920, 1080, true);
    const Eigen::Isometry3d wp = test::testWorldFromProjector();
    ScreenFitOptions fit;
    fit.aspect = 16.0 / 9.0;
    const VirtualScreen s =
        fitVirtualScreen(test::testEye(), projectorFootprint(surface, projector, wp),
                         Eigen::Vector3d(0, -1, 0), fit);
    content = test::screenQuad(s, test::chessboardTexture(9, 6, 96, 96));
    in.content = &content;
    in.view = OffAxisView::make(test::testEye(), s, 1920, 1080);
    in.surface = &surface;
    in.projector = projector;
    in.world_from_projector = wp;
  }
};

const Inputs& inputs() {
  static const Inputs i;
  return i;
}

void BM_CpuCorrection1080p(benchmark::State& state) {
  const Inputs& i = inputs();
  CpuCorrectionRenderer r;
  (void)r.render(i.in);  // builds the lens map once, as a live loop does
  double pass1 = 0, raster = 0, shade = 0, predistort = 0;
  for (auto _ : state) {
    cv::Mat out = r.render(i.in);
    benchmark::DoNotOptimize(out.data);
    pass1 += r.timings().pass1_ms;
    raster += r.timings().pass2_raster_ms;
    shade += r.timings().pass2_shade_ms;
    predistort += r.timings().predistort_ms;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["pass1_ms"] = pass1 / n;
  state.counters["pass2_raster_ms"] = raster / n;
  state.counters["pass2_shade_ms"] = shade / n;
  state.counters["predistort_ms"] = predistort / n;
  state.counters["triangles"] = static_cast<double>(i.surface.triangles.size());
  state.counters["threads"] = cv::getNumThreads();
}
// Real time is the figure; process CPU time (all threads) tells what it would be on idle cores
// when the machine is shared.
BENCHMARK(BM_CpuCorrection1080p)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_GlCorrection1080p(benchmark::State& state) {
  static std::unique_ptr<test::HiddenGlContext> context;
  if (!context) context = std::make_unique<test::HiddenGlContext>();
  if (!context->ok()) {
    state.SkipWithError(("no OpenGL 3.3 context: " + context->error()).c_str());
    return;
  }
  context->makeCurrent();
  const Inputs& i = inputs();
  GlCorrectionRenderer r;
  state.SetLabel(r.glDescription());
  (void)r.render(i.in);
  for (auto _ : state) {
    cv::Mat out = r.render(i.in);  // includes uploading the mesh and reading the image back
    benchmark::DoNotOptimize(out.data);
  }
  state.counters["triangles"] = static_cast<double>(i.surface.triangles.size());
}
BENCHMARK(BM_GlCorrection1080p)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace

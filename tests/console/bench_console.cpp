// The console's 3D view under a live Kinect v2 cloud (issue: the operator console, ">= 20 frames
// per second with a live Kinect v2 cloud on this machine under Xvfb"): the frame loop runs on its
// thread on the living-room scene (512x424 depth, every pixel in the cloud), and each iteration
// is one redraw of the whole console window after a new frame arrived: the cloud, lines, preview
// and rear images updated, and Render(). A scripted pan slider move every 10 redraws keeps the
// platform moving. Counters: redraw median (ms) and the redraw rate it allows (fps).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "console/console_engine.hpp"
#include "console/console_window.hpp"

namespace {

air::console::ConsoleOptions livingRoom(int cloud_stride) {
  air::console::ConsoleOptions eo;
  eo.scene = "living_room";
  eo.cloud_stride = cloud_stride;
  return eo;
}

/// The console on the living room without its projector window, the frame loop started and past
/// its first frames.
struct LiveConsole {
  explicit LiveConsole(int cloud_stride)
      : engine(livingRoom(cloud_stride)), window(engine, withoutProjector()) {
    engine.start();
    engine.waitForFrame(3, 120.0);
  }
  ~LiveConsole() { engine.stop(); }
  LiveConsole(const LiveConsole&) = delete;
  LiveConsole& operator=(const LiveConsole&) = delete;
  static air::console::ConsoleWindowOptions withoutProjector() {
    air::console::ConsoleWindowOptions wo;
    wo.projector = false;
    return wo;
  }
  air::console::ConsoleEngine engine;
  air::console::ConsoleWindow window;
};

void BM_ConsoleView_LiveKinectV2Cloud(benchmark::State& state) {
  LiveConsole console(2);
  air::console::ConsoleEngine& engine = console.engine;
  air::console::ConsoleWindow& window = console.window;
  std::uint64_t seen = 0;
  size_t points = 0;
  int k = 0;
  std::vector<double> ms;
  for (auto _ : state) {
    state.PauseTiming();
    if (++k % 10 == 0) window.setSlider("pan", (k / 10) % 2 == 0 ? 10.0 : -10.0);
    const auto f = engine.latest();
    engine.waitForFrame((f ? f->index : 0) + 1, 60.0);
    state.ResumeTiming();
    window.renderOnce();
    state.PauseTiming();
    ms.push_back(window.stats().render_ms.back());
    const auto now = engine.latest();
    points = now ? now->cloud.points.size() : 0;
    seen = now ? now->index : 0;
    state.ResumeTiming();
  }
  engine.stop();
  std::nth_element(ms.begin(), ms.begin() + static_cast<std::ptrdiff_t>(ms.size() / 2), ms.end());
  const double median = ms.empty() ? 0.0 : ms[ms.size() / 2];
  state.counters["redraw_median_ms"] = median;
  state.counters["view_fps"] = median > 0.0 ? 1000.0 / median : 0.0;
  state.counters["cloud_points"] = static_cast<double>(points);
  state.counters["loop_frames"] = static_cast<double>(seen);
}
BENCHMARK(BM_ConsoleView_LiveKinectV2Cloud)->Unit(benchmark::kMillisecond)->Iterations(60);

// The console as it runs: the window redraws as fast as it can while the frame loop runs beside
// it, taking each new frame when there is one (a scripted run: the pan slider moves every 10
// redraws). Counters: the redraw median and rate, and how many loop frames reached the view.
void BM_ConsoleView_ScriptedRun(benchmark::State& state) {
  LiveConsole console(static_cast<int>(state.range(0)));
  air::console::ConsoleEngine& engine = console.engine;
  air::console::ConsoleWindow& window = console.window;
  int k = 0;
  const int shown0 = window.stats().frames_shown;
  const size_t first = window.stats().render_ms.size();
  for (auto _ : state) {
    if (++k % 10 == 0) window.setSlider("pan", (k / 10) % 2 == 0 ? 10.0 : -10.0);
    window.renderOnce();
  }
  engine.stop();
  std::vector<double> ms(window.stats().render_ms.begin() + static_cast<std::ptrdiff_t>(first),
                         window.stats().render_ms.end());
  std::nth_element(ms.begin(), ms.begin() + static_cast<std::ptrdiff_t>(ms.size() / 2), ms.end());
  const double median = ms.empty() ? 0.0 : ms[ms.size() / 2];
  state.counters["redraw_median_ms"] = median;
  state.counters["view_fps"] = median > 0.0 ? 1000.0 / median : 0.0;
  state.counters["frames_shown"] = window.stats().frames_shown - shown0;
}
// Argument: the cloud's stride (1: all 217k pixels of the Kinect v2; 2: the console's default).
BENCHMARK(BM_ConsoleView_ScriptedRun)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(150)
    ->Arg(2)
    ->Arg(1);

}  // namespace

namespace {
// The same redraw with the frame loop stopped (one frame shown again and again, every view
// updated each time): the window's own cost, without the loop competing for the two cores.
void BM_ConsoleView_RedrawOnly(benchmark::State& state) {
  air::console::ConsoleOptions eo;
  air::console::ConsoleEngine engine(eo);
  for (int i = 0; i < 3; ++i) engine.stepOnce();
  air::console::ConsoleWindowOptions wo;
  wo.projector = false;
  air::console::ConsoleWindow window(engine, wo);
  for (auto _ : state) {
    window.invalidate();
    window.renderOnce();
  }
}
BENCHMARK(BM_ConsoleView_RedrawOnly)->Unit(benchmark::kMillisecond)->Iterations(30);
}  // namespace

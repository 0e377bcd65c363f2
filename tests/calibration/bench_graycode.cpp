// Gray-code projector calibration speed: decoding and calibrating 5 board poses captured by a
// 1280x1024 camera of a 1280x800 projector (target: <= 1 s on the project's 2-core machine).
// The captures are rendered once, outside the timed loops.
#include <benchmark/benchmark.h>

#include <chrono>

#include "calibration/graycode_calibration.hpp"
#include "graycode_synth.hpp"

namespace {

using air::GrayCodePose;

struct Captures {
  air::testing::GrayCodeScene scene;
  std::vector<GrayCodePose> poses;
};

const Captures& captures() {
  static const Captures c = [] {
    Captures out;
    out.scene = air::testing::airLikeGrayCodeScene({1280, 1024}, {1280, 800});
    const air::testing::GrayCodeRenderer renderer(out.scene);
    const auto truth = air::testing::graycodeBoardPoses(out.scene, 5);
    for (size_t i = 0; i < truth.size(); ++i)
      out.poses.push_back(
          renderer.render(truth[i], "pose_" + std::to_string(i), static_cast<unsigned>(i) + 1u)
              .pose);
    return out;
  }();
  return c;
}

air::GrayCodeCalibrationOptions options() {
  air::GrayCodeCalibrationOptions o;
  o.board = captures().scene.board;
  o.projector = captures().scene.projector.size();
  return o;
}

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The whole job: decode 5 poses (board detection, windows, local homographies) and calibrate
/// (camera, projector, stereo). Counters split it into its two stages.
void BM_GrayCodeDecodeAndCalibrate5Poses(benchmark::State& state) {
  const Captures& c = captures();
  double decode_s = 0.0;
  double calibrate_s = 0.0;
  double projector_rms = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    air::GrayCodeCalibrator calibrator(options());
    for (const GrayCodePose& p : c.poses) calibrator.addPose(p);
    const auto t1 = std::chrono::steady_clock::now();
    decode_s += since(t0);
    const air::GrayCodeCalibration r = calibrator.calibrate();
    calibrate_s += since(t1);
    projector_rms = r.projector_rms;
    benchmark::DoNotOptimize(r);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["decode_s"] = decode_s / n;
  state.counters["calibrate_s"] = calibrate_s / n;
  state.counters["projector_rms_px"] = projector_rms;
}
BENCHMARK(BM_GrayCodeDecodeAndCalibrate5Poses)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

/// One pose: board detection (coarse, then on the board's region), decoding of the corner
/// windows and their local homographies.
void BM_GrayCodeDecodeOnePose(benchmark::State& state) {
  const Captures& c = captures();
  const air::GrayCodeDecoder decoder(c.scene.projector.size());
  for (auto _ : state) {
    const air::GrayCodePoseCorners corners = decoder.projectorCorners(c.poses[1], c.scene.board);
    benchmark::DoNotOptimize(corners);
  }
}
BENCHMARK(BM_GrayCodeDecodeOnePose)->Unit(benchmark::kMillisecond)->UseRealTime();

/// For comparison: detectBoard on the whole 1280x1024 white image, which the decoder avoids.
void BM_FullImageDetectBoardOnePose(benchmark::State& state) {
  const Captures& c = captures();
  const cv::Mat& white = c.poses[1].images[c.poses[1].images.size() - 2];
  for (auto _ : state) {
    const air::BoardDetection d = air::detectBoard(white, c.scene.board);
    benchmark::DoNotOptimize(d);
  }
}
BENCHMARK(BM_FullImageDetectBoardOnePose)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

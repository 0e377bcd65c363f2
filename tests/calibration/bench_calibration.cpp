// Solve time of each calibration step from saved captures (issue 3: all steps together <= 5 s):
// front color intrinsics, motor axes, rear camera, projector after Kimura et al., and the
// projector by Gray code (5 board poses: decoding and calibration). The captures come from the
// virtual rig once, before any timing (a few minutes: rendering and board detection); only the
// solves are timed.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <string>

#include "calibration/graycode_calibration.hpp"
#include "sim/scene.hpp"
#include "sim/sim_calibration.hpp"
#include "sim/virtual_rig.hpp"

namespace {

using air::sim::SimCalibrationResult;

struct Captures {
  SimCalibrationResult wizard;           // steps with their captures, rig before each step
  std::vector<air::GrayCodePose> poses;  // the Gray-code images, in memory
  air::GrayCodeCalibrationOptions graycode;
};

const Captures& captures() {
  static const Captures c = [] {
    setenv("AIR_RESOURCE_DIR", AIR_RESOURCE_DIR_FOR_BENCH, 0);
    Captures out;
    {
      air::sim::VirtualRig rig(air::sim::loadScene("calibration"), 1);
      air::sim::SimCalibrationOptions o = air::sim::defaultSimCalibrationOptions();
      o.keep_captures = true;
      out.wizard = air::sim::calibrateVirtualRig(rig, o);
    }
    air::sim::VirtualRig rig(air::sim::loadScene("calibration"), 1);
    air::sim::SimGrayCodeOptions g;
    g.poses = 5;
    g.camera = out.wizard.rig.front.color;  // the intrinsics step's camera, as a rig would use
    g.on_pose = [&out](const air::GrayCodePose& p) { out.poses.push_back(p); };
    air::sim::calibrateGrayCodeOnVirtualRig(rig, g);
    for (const air::sim::Board& b : rig.scene().boards)
      if (b.name == g.board) {
        out.graycode.board.cols = b.cols;
        out.graycode.board.rows = b.rows;
        out.graycode.board.square = b.square;
      }
    out.graycode.projector = rig.projector().resolution();
    out.graycode.camera = g.camera;
    return out;
  }();
  return c;
}

/// Solves the wizard step with id `id` again from its captures, on the rig it started from.
void solveStep(benchmark::State& state, const std::string& id) {
  const Captures& c = captures();
  size_t index = 0;
  while (index < c.wizard.wizard->stepCount() && c.wizard.wizard->steps()[index]->id() != id)
    ++index;
  if (index == c.wizard.wizard->stepCount()) {
    state.SkipWithError(("no step " + id).c_str());
    return;
  }
  air::WizardStep& step = *c.wizard.wizard->steps().at(index);
  double rms = 0.0;
  for (auto _ : state) {
    air::RigCalibration rig = c.wizard.rig_before_step.at(index);
    const air::StepReport r = step.solve(&rig);
    benchmark::DoNotOptimize(rig);
    if (!r.per_capture_px.empty()) rms = r.per_capture_px.front().second;
  }
  state.SetLabel(step.id());
  state.counters["first_capture_rms_px"] = rms;
}

void BM_SolveFrontIntrinsics(benchmark::State& state) {
  solveStep(state, "front_intrinsics");
}
void BM_SolveFrontDepthToColor(benchmark::State& state) {
  solveStep(state, "front_depth");
}
void BM_SolveRearDepthToColor(benchmark::State& state) {
  solveStep(state, "rear_depth");
}
void BM_SolveMotorAxes(benchmark::State& state) {
  solveStep(state, "motor_axes");
}
void BM_SolveServoLag(benchmark::State& state) {
  solveStep(state, "servo_lag");
}
void BM_SolveRearCamera(benchmark::State& state) {
  solveStep(state, "rear_camera");
}
void BM_SolveProjectorKimura(benchmark::State& state) {
  solveStep(state, "projector");
}

/// Gray code from the saved images: decoding (board, corner windows, local homographies) and
/// calibration (camera fixed, projector, stereo).
void BM_SolveProjectorGrayCode5Poses(benchmark::State& state) {
  const Captures& c = captures();
  double decode_s = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    air::GrayCodeCalibrator calibrator(c.graycode);
    for (const air::GrayCodePose& p : c.poses) calibrator.addPose(p);
    decode_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const air::GrayCodeCalibration r = calibrator.calibrate();
    benchmark::DoNotOptimize(r);
  }
  state.counters["decode_s"] = decode_s / static_cast<double>(state.iterations());
  state.counters["poses"] = static_cast<double>(c.poses.size());
}

/// Every step in turn, as one calibration of the rig solves them.
void BM_SolveAllSteps(benchmark::State& state) {
  const Captures& c = captures();
  for (auto _ : state) {
    for (size_t i = 0; i < c.wizard.wizard->stepCount(); ++i) {
      air::RigCalibration rig = c.wizard.rig_before_step.at(i);
      benchmark::DoNotOptimize(c.wizard.wizard->steps()[i]->solve(&rig));
    }
    air::GrayCodeCalibrator calibrator(c.graycode);
    for (const air::GrayCodePose& p : c.poses) calibrator.addPose(p);
    benchmark::DoNotOptimize(calibrator.calibrate());
  }
}

BENCHMARK(BM_SolveFrontIntrinsics)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SolveFrontDepthToColor)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SolveRearDepthToColor)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SolveMotorAxes)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SolveServoLag)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SolveRearCamera)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SolveProjectorKimura)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SolveProjectorGrayCode5Poses)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SolveAllSteps)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

#pragma once
// Runs the whole calibration on the virtual rig, hands-free: the same wizard steps a person
// follows, with the rig moving its own boards, motors and projector (`air calibrate all --sim`,
// and the console's unattended wizard).
#include <functional>
#include <string>
#include <vector>

#include "calibration/calibration_steps.hpp"
#include "calibration/rig_comparison.hpp"
#include "sim/virtual_rig.hpp"

namespace air::sim {

struct SimCalibrationOptions {
  bool intrinsics = true;  ///< calibrate the front color camera (else its factory values)
  SweepPlan sweep;
  /// Commanded platform poses for the rear step (turned round to face the rear boards).
  std::vector<PanTilt> rear_poses;
  /// Commanded platform poses for the projector step (non-coplanar views of the wall).
  std::vector<PanTilt> projector_poses;
  /// Names of the scene's boards used by each step.
  std::string intrinsics_board = "intrinsics_board";
  std::string axis_board = "axis_board";
  std::string rear_board = "rear_board";
  /// Called after every capture: step id, progress, verdict.
  std::function<void(const WizardStep&, const CaptureVerdict&)> on_capture;
  /// Called when a step has been solved.
  std::function<void(const StepReport&)> on_step;
};

struct SimCalibrationResult {
  RigCalibration rig;  ///< the calibrated rig (commanded-zero gauge)
  std::vector<StepReport> reports;
  RigErrors errors;  ///< against the scene's true rig
  int captures = 0;
  int rejected = 0;
  double seconds = 0.0;                                       ///< wall time
  std::vector<std::pair<std::string, double>> solve_seconds;  ///< per step
};

/// Default plans for the shipped calibration scene.
SimCalibrationOptions defaultSimCalibrationOptions();

/// What the rig knows before calibrating: the cameras' factory depth and color models
/// (color_from_depth included) from the scene, everything else nominal (ideal axes, a nominal
/// projector, the rear camera roughly behind).
RigCalibration nominalRig(const RigCalibration& truth);

/// Throws InvalidInput (nothing changed) when a step refuses its captures, naming the step.
SimCalibrationResult calibrateVirtualRig(VirtualRig& rig, const SimCalibrationOptions& options);

}  // namespace air::sim

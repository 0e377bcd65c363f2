#pragma once
// Runs the whole calibration on the virtual rig, hands-free: the same wizard steps a person
// follows, with the rig moving its own boards, motors and projector (`air calibrate all --sim`,
// and the console's unattended wizard).
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "calibration/calibration_steps.hpp"
#include "calibration/graycode_step.hpp"
#include "calibration/rig_comparison.hpp"
#include "sim/virtual_rig.hpp"

namespace air::sim {

struct SimCalibrationOptions {
  /// Calibrate both RGB-D cameras (colour intrinsics, then depth intrinsics and color_from_depth
  /// jointly); false trusts their factory models (the paper's assumption).
  bool intrinsics = true;
  SweepPlan sweep;
  ServoLagPlan servo_lag;
  /// Commanded platform poses for the rear step (turned round to face the rear boards).
  std::vector<PanTilt> rear_poses;
  /// Commanded platform poses for the projector step (non-coplanar views of the wall).
  std::vector<PanTilt> projector_poses;
  /// Names of the scene's boards used by each step.
  std::string intrinsics_board = "intrinsics_board";
  std::string axis_board = "axis_board";
  std::string rear_board = "rear_board";
  std::string rear_intrinsics_board = "rear_intrinsics_board";
  /// Farther poses of the intrinsics board's print (1.4-2.3 m in the calibration scene): the
  /// front depth-colour step takes them after the intrinsics board's own (its depth correction
  /// needs distances over the working range); a scene without one uses the intrinsics board's
  /// poses alone.
  std::string depth_board = "depth_board";
  /// Called after every capture: step id, progress, verdict.
  std::function<void(const WizardStep&, const CaptureVerdict&)> on_capture;
  /// Called when a step has been solved.
  std::function<void(const StepReport&)> on_step;
  /// Keep the wizard, its steps' captures and the rig before each step in the result (to solve
  /// the steps again from the same captures, e.g. to time them).
  bool keep_captures = false;
  /// Only the projector, by Gray code (GrayCodeProjectorStep): the scene's `graycode_board`
  /// through its poses with the platform at zero, from `start` (its colour camera kept fixed;
  /// default: the nominal rig, whose factory colour camera is calibrated with the projector).
  bool graycode_only = false;
  std::string graycode_board = "graycode_board";
  std::optional<RigCalibration> start;
  /// With graycode_only: each accepted pose's camera images (e.g. to show what was decoded).
  std::function<void(const GrayCodePose&)> on_graycode_pose;
};

struct SimCalibrationResult {
  RigCalibration rig;  ///< the calibrated rig (commanded-zero gauge)
  /// What the rig knew before: the devices' factory models, the rest nominal (nominalRig).
  RigCalibration factory;
  std::vector<StepReport> reports;
  RigErrors errors;  ///< against the scene's true rig
  int captures = 0;
  int rejected = 0;
  double seconds = 0.0;                                       ///< wall time
  std::vector<std::pair<std::string, double>> solve_seconds;  ///< per step
  /// With keep_captures: the wizard (its steps hold their captures) and, per step, the rig it
  /// started from: wizard->steps()[i]->solve(&copy of rig_before_step[i]) solves step i again.
  std::shared_ptr<CalibrationWizard> wizard;
  std::vector<RigCalibration> rig_before_step;
};

/// Default plans for the shipped calibration scene.
SimCalibrationOptions defaultSimCalibrationOptions();

/// What the rig knows before calibrating: what its cameras report (their factory depth and color
/// models, color_from_depth included: RgbdSource::intrinsics(), never the truth), everything else
/// nominal (ideal axes in the rig's chain order, a nominal projector of the projector's
/// resolution, the rear camera roughly behind, up along -y).
RigCalibration nominalRig(VirtualRig& rig);

/// The whole calibration as a session one action at a time, so a console can show each capture
/// and let the user accept or redo a step: the same steps, scene moves and captures as
/// calibrateVirtualRig, which is tick() until it returns false. The rig must outlive it.
class SimCalibrationSession {
 public:
  /// Sets the scene up for the first step. Throws InvalidInput naming a missing board.
  SimCalibrationSession(VirtualRig& rig, const SimCalibrationOptions& options);
  ~SimCalibrationSession();
  SimCalibrationSession(const SimCalibrationSession&) = delete;
  SimCalibrationSession& operator=(const SimCalibrationSession&) = delete;

  /// Moves the board and the platform and shows the pattern for the current step's next
  /// capture (what a person would do before pressing "capture").
  void prepareCapture();
  /// Grabs the cameras and hands the capture to the current step (preparing it first when
  /// prepareCapture was not called). Throws InvalidInput naming the step when it has used all its
  /// attempts, DeviceError when a camera gives no frame.
  CaptureVerdict capture();
  /// Solves the current step (its result is pending until accept()); throws InvalidInput with the
  /// step's reason when it refuses, the rig untouched.
  const StepReport& solve();
  /// Applies the solved step and sets the scene up for the next one.
  void accept();
  /// Forgets the current step's captures (and its pending result) and starts it again.
  void redo();
  /// Hands-free: one capture, or the solve once the step has its captures, or the accept after a
  /// solve. False when every step is done.
  bool tick();

  bool finished() const;
  bool solved() const;  ///< the current step is solved and waits for accept() or redo()
  const StepReport& pendingReport() const;
  CalibrationWizard& wizard();
  const CalibrationWizard& wizard() const;
  const RgbdFrame& lastFront() const;  ///< the front frame of the last capture
  /// The frame the last capture's overlay belongs to: the front one, or the rear one when the
  /// step captures the rear camera alone (its intrinsics and depth steps).
  const RgbdFrame& lastSeen() const;
  int attempts() const;  ///< captures of the current step so far
  /// With graycode_only: the Gray-code step (its result() once solved); null otherwise.
  const GrayCodeProjectorStep* graycodeStep() const;
  int maxAttempts() const;  ///< captures the current step may take
  /// The result so far (the calibrated rig once finished()).
  SimCalibrationResult result() const;

 private:
  void addGrayCodeOnly();
  struct StepPlan;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Throws InvalidInput (nothing changed) when a step refuses its captures, naming the step.
SimCalibrationResult calibrateVirtualRig(VirtualRig& rig, const SimCalibrationOptions& options);

// ------------------------------------------------------------------ Gray code

struct SimGrayCodeOptions {
  std::string board = "graycode_board";  ///< the scene's printed board moved through its poses
  int poses = 0;                         ///< board poses to use; 0: all of the board's
  PanTilt platform;                      ///< commanded platform pose while capturing
  /// Known front color intrinsics, kept fixed; without, the camera is calibrated from the same
  /// poses (see GrayCodeCalibrationOptions::camera).
  std::optional<PinholeCamera> camera;
  /// Waited after each show(); the virtual projector has none, a live one needs it (the same
  /// code path: the virtual rig's clock moves by it).
  double latency_s = 0.05;
  std::function<void(const WizardStep&, const CaptureVerdict&)> on_capture;
  std::function<void(const GrayCodePose&)> on_pose;  ///< each accepted pose's images
};

struct SimGrayCodeResult {
  GrayCodeCalibration calibration;
  StepReport report;
  CameraProjectorPair truth;     ///< front color camera, projector, color_from_projector
  CameraProjectorErrors errors;  ///< calibration against `truth`
  int captures = 0;
  int rejected = 0;
  double seconds = 0.0;  ///< wall time, capture included
};

/// The scene's true front color camera, projector and color_from_projector (metres).
CameraProjectorPair trueFrontColorAndProjector(const RigCalibration& truth);

/// Gray-code projector calibration live on the virtual rig's ports: the platform goes to
/// `platform`, the board through its poses, and GrayCodeProjectorStep shows the sequence and
/// grabs the front color camera for each. Throws InvalidInput naming why when too few poses pass
/// the checks or the calibration refuses.
SimGrayCodeResult calibrateGrayCodeOnVirtualRig(VirtualRig& rig, const SimGrayCodeOptions& options);

}  // namespace air::sim

#pragma once
// The Gray-code projector calibration (Moreno & Taubin) as a wizard step that drives the devices
// itself: per board pose it shows graycodePatterns() on a ProjectorSink one image at a time, waits
// until a frame of the RgbdSource's color camera can show it (projector and camera latency), keeps
// that frame's image, then decodes the pose and checks it: board not found, too blurred, too
// little image coverage, pose too close to an earlier one, patterns not decoded. Every capture is
// one whole board pose. The virtual rig's ports and a live rig's go through the same code.
#include <functional>
#include <string>
#include <vector>

#include "calibration/calibration_steps.hpp"
#include "calibration/graycode_calibration.hpp"
#include "ports/device_ports.hpp"

namespace air {

struct GrayCodeStepOptions {
  /// Board, projector size, decoding, and the camera's intrinsics when known (kept fixed).
  GrayCodeCalibrationOptions calibration;
  int poses_needed = 6;
  CaptureQuality quality;  ///< sharpness, coverage and pose change of each pose's board
  /// From show() until a camera frame can hold the new image: the projector's input lag plus the
  /// camera's exposure. Frames stamped earlier than show + latency are dropped.
  double latency_s = 0.1;
  /// More stale frames than this in a row for one pattern is a device error (a stuck clock).
  int max_stale_frames = 60;

  /// Empty when valid; otherwise a reason naming the field.
  std::string invalidReason() const;
};

/// Lets `seconds` of the rig's time pass: a live rig sleeps, the virtual rig moves its clock.
using RigWait = std::function<void(double seconds)>;

/// Sleeps on the steady clock (for live rigs).
RigWait sleepingWait();

class GrayCodeProjectorStep final : public WizardStep {
 public:
  /// `camera` must deliver color; `clock` is the one its frames are stamped with. Throws
  /// InvalidInput for invalid options or a projector whose resolution differs from the options'.
  GrayCodeProjectorStep(ProjectorSink& projector, RgbdSource& camera, const Clock& clock,
                        RigWait wait, GrayCodeStepOptions options);

  std::string id() const override { return "projector_graycode"; }
  std::string title() const override { return "Projector (Gray code on a printed board)"; }
  std::string instructions() const override;
  /// Captures one board pose: the whole sequence through the ports (the frames in `input` are
  /// not used; input.rig is). Throws DeviceError when the camera stops or never catches up.
  CaptureVerdict capture(const CaptureInput& input) override;
  StepProgress progress() const override;
  /// Calibrates; writes the projector, front_from_projector (through the rig's front
  /// color_from_depth) and, when the camera was calibrated here, the front color camera.
  StepReport solve(RigCalibration* rig) override;
  void reset() override;

  /// Shows the sequence and returns the camera's images (grey) of one pose, unchecked.
  GrayCodePose captureSequence(const std::string& name);
  /// Called with each accepted pose's images (e.g. to save a capture folder).
  void setPoseObserver(std::function<void(const GrayCodePose&)> observer) {
    observer_ = std::move(observer);
  }
  /// The complete result of the last successful solve().
  const GrayCodeCalibration& result() const { return result_; }
  const GrayCodeCalibrator& calibrator() const { return calibrator_; }

 private:
  ProjectorSink& projector_;
  RgbdSource& camera_;
  const Clock& clock_;
  RigWait wait_;
  GrayCodeStepOptions options_;
  std::vector<cv::Mat> patterns_;
  GrayCodeCalibrator calibrator_;
  std::vector<std::vector<cv::Point2f>> accepted_corners_;  // per accepted pose, for pose change
  int rejected_ = 0;
  int captured_ = 0;
  std::function<void(const GrayCodePose&)> observer_;
  GrayCodeCalibration result_;
};

}  // namespace air

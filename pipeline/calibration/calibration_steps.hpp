#pragma once
// The wizard's steps for AIR's rig: intrinsics of a color camera, the motor axes, the rear camera
// and the projector (Kimura et al., with depth). Each runs its quality checks on every capture.
#include <memory>
#include <vector>

#include "calibration/chessboard.hpp"
#include "calibration/depth_color_calibration.hpp"
#include "calibration/intrinsics_calibration.hpp"
#include "calibration/motor_axis_calibration.hpp"
#include "calibration/projector_calibration.hpp"
#include "calibration/rear_camera_calibration.hpp"
#include "calibration/wizard.hpp"

namespace air {

struct CaptureQuality {
  double min_sharpness = 30.0;    ///< BoardDetection::sharpness (contrast-normalised)
  double min_coverage = 0.01;     ///< board bounding box over the image area
  double min_pose_change = 0.02;  ///< mean corner shift over the image diagonal
  /// ...or at least this turn of the board (a board tilted the other way about its centre moves
  /// its corners little, yet is the view a calibration needs most)
  double min_pose_turn_deg = 8.0;
};

/// How far apart two views of one planar board are: the mean corner shift over the image
/// diagonal, and the angle between the board's two orientations as a nominal pinhole camera
/// (focal length 0.6 x image width, centred) sees them from the corners alone. Both views hold
/// the same corners in the same order as `object` (metres or any unit, z = 0).
struct PoseChange {
  double shift = 0.0;     ///< mean corner shift / image diagonal
  double turn_deg = 0.0;  ///< rotation between the two board orientations
  /// Whether the second view is new enough next to the first under `q`.
  bool distinct(const CaptureQuality& q) const {
    return shift >= q.min_pose_change || turn_deg >= q.min_pose_turn_deg;
  }
};
PoseChange poseChange(const std::vector<cv::Point3f>& object, const std::vector<cv::Point2f>& a,
                      const std::vector<cv::Point2f>& b, cv::Size image);

enum class WhichCamera { FrontColor, RearColor };

/// Intrinsics of a color camera from a hand-held (or, on the virtual rig, moved) board.
std::unique_ptr<WizardStep> makeIntrinsicsStep(WhichCamera camera, const BoardSpec& board,
                                               int views_needed = 12,
                                               const CaptureQuality& quality = {});

/// Depth intrinsics and color_from_depth of an RGB-D camera, jointly, from a board seen by its
/// colour and depth cameras at several tilts (calibrateDepthToColor; the colour intrinsics from
/// the step before), with the depth camera's range bias where `options` give it a period (a
/// time-of-flight camera's; set correction_period_m to 0 for a structured-light one). Ids
/// "front_depth" and "rear_depth".
std::unique_ptr<WizardStep> makeDepthColorStep(WhichCamera camera, const BoardSpec& board,
                                               int views_needed = 12,
                                               const CaptureQuality& quality = {},
                                               const DepthColorOptions& options = {});

/// One capture of a motor-axes sweep plan: the sweep it belongs to and the commanded pose.
struct SweepPose {
  enum class Sweep { Pan, Tilt, Extra };
  Sweep sweep = Sweep::Pan;
  PanTilt pose;
};

struct SweepPlan {
  double pan_span_deg = 60.0;  ///< symmetric about 0
  double tilt_span_deg = 40.0;
  int steps = 13;             ///< captures per sweep
  bool extra_corners = true;  ///< eight combined pan/tilt captures (at 1/3 and 2/3 of the spans)
  /// After each sweep, back through every other pose (from the other side: the servos'
  /// hysteresis, MotorAxis::hysteresis, is fitted from the difference).
  bool return_pass = true;

  /// Empty when the plan can determine the axes under `o` (each sweep spans at least
  /// o.min_sweep_deg with at least o.min_samples captures); otherwise why not, naming the field.
  std::string invalidReason(const MotorCalibrationOptions& o = {}) const;
  /// The captures in the order the platform visits them, on the step's 0.5 deg grid: the pan
  /// sweep (tilt 0) up then back, the tilt sweep (pan 0) likewise, then the combined extras. The
  /// board must stay in view at each of these (and only these) poses.
  std::vector<SweepPose> poses() const;
};

/// A fixed board a couple of metres away fills little of the image: the coverage check that
/// suits hand-held intrinsics captures is relaxed for the steps with fixed boards.
CaptureQuality fixedBoardQuality();

/// Motor axes: the platform turns through the plan while one board stays fixed in view. A plan
/// that cannot determine the axes (a sweep too small, too few captures) is refused here, before
/// anything is captured (InvalidInput).
std::unique_ptr<WizardStep> makeMotorAxesStep(const BoardSpec& board, const SweepPlan& plan = {},
                                              const CaptureQuality& quality = fixedBoardQuality());

/// The servo lag: the platform rests at one end of a move, then moves at the plan's speed to the
/// other and back while the front camera keeps capturing the fixed board; each frame's board pose
/// says where the platform really was (frames are stamped mid-exposure), the readings what was
/// sent. Fits each axis's lag_s (with the hysteresis of the motor step) and reports how far the
/// believed angle is from the measured one while moving, before and after. At full speed a camera
/// exposing for ~20 ms smears the board over a hundred pixels (no corners are found): the virtual
/// rig's motion blur is off by default until the fit works at two speeds (ServoLagPlan).
struct ServoLagPlan {
  double pan_from_deg = -12.5, pan_to_deg = 12.5;
  double tilt_from_deg = -10.0, tilt_to_deg = 10.0;
  /// Speed of the moves (deg/s); 0: the servos' full speed. A camera's exposure smears what it
  /// sees while the platform turns (10-33 ms indoors: 3-10 deg at a hobby servo's 300 deg/s, no
  /// board found), so the moves are slow: 30 deg/s smears 0.6 deg in 20 ms. Each axis comes to
  /// rest at `from` the way its first move goes (from 2 deg short), so that move sets off as the
  /// platform rests and its trail against that rest is the lag alone, whatever the dead band
  /// left (moves that both reverse cannot tell the lag from the shortfall); the move back
  /// reverses and shows the dead band's shortfall (MotorAxis::followingCommand).
  double speed_deg_s = 30.0;
  /// Captures after each command: enough to cover the move, the lag and the settling (at 30 Hz,
  /// 25 deg at 30 deg/s is 25 frames).
  int frames_per_move = 36;
  std::string invalidReason() const;
};
std::unique_ptr<WizardStep> makeServoLagStep(const BoardSpec& board, const ServoLagPlan& plan = {},
                                             const CaptureQuality& quality = fixedBoardQuality());

/// Rear camera: the platform turned to `poses` (commanded), a board seen by both cameras.
std::unique_ptr<WizardStep> makeRearCameraStep(const BoardSpec& board, std::vector<PanTilt> poses,
                                               const CaptureQuality& quality = fixedBoardQuality());

/// Projector (Kimura): projected chessboards of several sizes on whatever surface is in front,
/// at several platform poses (non-coplanar views of one wall).
std::unique_ptr<WizardStep> makeProjectorStep(cv::Size projector, const std::vector<PanTilt>& poses,
                                              const CaptureQuality& quality = fixedBoardQuality());

/// A chessboard pattern for the projector: `cols` x `rows` inner corners, squares of integer size
/// centred in the image; `corners` gets the inner corners in projector pixel coordinates.
cv::Mat projectorChessboard(cv::Size projector, int cols, int rows,
                            std::vector<cv::Point2f>* corners);

}  // namespace air

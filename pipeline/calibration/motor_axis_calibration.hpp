#pragma once
// Motor-axis calibration (paper eq. 1, design.md §4): the platform turns about one axis at a time
// through a sweep while a board stays fixed; the board's poses give the axes.
//
// Two models are fitted to the same captures:
//  - the paper's: both axes through the front camera centre, gain 1, offset 0; each direction
//    starts as the least-squares axis of the sweep's relative rotations (the paper's "least mean
//    square") and is then refined with the board pose over the corners' reprojection error;
//  - the full model: each axis a line (direction and point) with a servo gain and a hysteresis
//    (dead band and backlash: the platform rests half of it short of the command on the side it
//    came from; fitted when a sweep approaches its poses from both sides), refined jointly with
//    the board pose over every corner's reprojection error (Ceres).
//
// Gauge: images see only relative motion, so a servo offset cannot be told apart from a rotation
// of the world frame about that axis (rotating the world and shifting the offset give identical
// images). AIR fixes the gauge as the paper does: world is the front camera's frame at commanded
// pan = tilt = 0, so calibrated offsets are 0 by definition. toCommandedZeroGauge() re-expresses
// any rig (e.g. the virtual rig's truth) in that gauge so the two can be compared.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "geometry/pinhole_camera.hpp"
#include "rig/pan_tilt_kinematics.hpp"

namespace air {

struct AxisSample {
  std::string label;
  PanTilt commanded;
  /// The side each axis came from (MotorReading's directions): with the servos' hysteresis the
  /// platform rests short of the command on that side.
  int pan_direction = 0;
  int tilt_direction = 0;
  /// Which stop of each servo the capture saw: captures with one id (>= 0) were taken while that
  /// axis rested where one command left it (it was not commanded anew in between), so they share
  /// where in its dead band it stopped; -1: a stop of its own. The capture step numbers them
  /// from the readings (a new id whenever the axis's command or direction changes).
  int pan_stop = -1;
  int tilt_stop = -1;
  std::vector<cv::Point2f> image_points;   ///< board corners in the front color image
  std::vector<cv::Point3f> object_points;  ///< the same corners in the board frame (metres)
};

struct MotorCalibrationInput {
  PinholeCamera camera;  ///< front color camera intrinsics
  Eigen::Isometry3d color_from_front = Eigen::Isometry3d::Identity();
  ChainOrder order = ChainOrder::PanOuter;
  std::vector<AxisSample> pan_sweep;   ///< tilt held still
  std::vector<AxisSample> tilt_sweep;  ///< pan held still
  std::vector<AxisSample> extra;       ///< optional views at other pan/tilt combinations
};

struct MotorCalibrationOptions {
  double min_sweep_deg = 10.0;  ///< a sweep spanning less is refused
  int min_samples = 3;          ///< per sweep
  int max_iterations = 200;
  /// Also refine the front color camera's focal lengths and distortion with the full model. It
  /// rescues a lens model from a few hand-held views that missed the image edges (where the
  /// sweeps put the board); with a good intrinsics step it adds variance (the focal length trades
  /// against the gains), so it is off by default.
  bool refine_intrinsics = false;
  /// How repeatably a servo stops where it is commanded (standard deviation, commanded degrees):
  /// a hobby servo stops anywhere in part of its dead band, a few hundredths of a degree from
  /// command to command. The full model gives every stop of each axis (AxisSample::pan_stop) its
  /// own small deviation from the servo model, held to this by a prior, so the images alone place
  /// the axes (a servo that stops 0.05 deg off would otherwise bend them to fit).
  double servo_repeatability_deg = 0.05;
  /// The corners' noise (px per coordinate) that weighs the repeatability's prior against them;
  /// 0: what a first fit leaves.
  double corner_sigma_px = 0.0;
  /// Fit each axis's wobble (MotorAxis::wobble, wobble_phase: the rotating part tilting by an
  /// amount proportional to sin(angle) about a fixed direction square to the axis, as a servo
  /// bearing's play does) with the full model. A line fitted by the images to an axis wobbling
  /// 0.05 deg leaves its direction 0.08 deg off and the platform's pose 0.02 deg off over pan
  /// +-30 deg (0.6 projector px at 2 m), which the line cannot follow.
  bool fit_wobble = true;
  /// The wobble's prior (standard deviation per component, deg): a bearing's play is a few
  /// hundredths of a degree; it keeps sweeps too short to tell a wobble from a turned axis
  /// (sin(angle) from angle) from inventing one.
  double wobble_prior_deg = 0.1;
};

struct SampleResidual {
  std::string label;
  PanTilt commanded;
  double rms_px = 0.0;
};

struct MotorModelFit {
  PanTiltKinematics kinematics;
  double rms_px = 0.0;  ///< corner reprojection RMS over all samples
  std::vector<SampleResidual> samples;
  Eigen::Isometry3d world_from_board = Eigen::Isometry3d::Identity();
  PinholeCamera camera;  ///< the front color camera used (refined when asked)
  /// Standard errors of the pan and tilt gains (the full model's covariance, scaled by the
  /// corners' noise as the fit leaves it; 0: not computed, as for the paper's model). The servos'
  /// stops scatter about the servo model (servo_repeatability_deg), so a gain from captures at
  /// rest is only as good as the sweep's span and count allow: the servo-lag step weighs its own
  /// gain, from the platform moving, against this.
  double pan_gain_sd = 0.0;
  double tilt_gain_sd = 0.0;
  /// The full model's corner RMS with each stop at its fitted deviation: the corners' own noise
  /// and whatever the model does not explain (0 for the paper's model, which has no deviations).
  double rms_with_stops_px = 0.0;
  /// How far the servos stopped off the servo model, RMS over the stops (degrees of command):
  /// what their dead band scatters (MotorCalibrationOptions::servo_repeatability_deg).
  double stop_rms_deg = 0.0;
};

struct MotorCalibrationResult {
  MotorModelFit paper;
  MotorModelFit full;
  /// Angle between each sample's measured relative rotation and the paper model's axis fit,
  /// degrees: the axis-fit residuals a plot shows.
  std::vector<double> pan_axis_residual_deg;
  std::vector<double> tilt_axis_residual_deg;
  bool full_model_supported = false;
  std::string verdict;  ///< one sentence: which model the data supports, and why
};

/// Throws InvalidInput with the reason for degenerate input (too few samples, sweep too small,
/// board poses that cannot be found).
MotorCalibrationResult calibrateMotorAxes(const MotorCalibrationInput& input,
                                          const MotorCalibrationOptions& options = {});

/// The platform's angles (commanded units, as PanTiltKinematics::worldFromFront takes them) at
/// which `motors` puts the camera where it saw the board's corners: the board's `points` (its
/// frame) fixed at `world_from_board`, projected through `camera` (`color_from_front`: the
/// camera from the front frame), the reprojection error minimised over the two angles (Ceres),
/// from `start`. This reads a turn from where the whole board lands in the image, its bearing,
/// which a corner detector's few-hundredths-of-a-pixel errors barely move; a board pose's own
/// rotation (solvePnP) comes from the pattern's foreshortening and errs an order of magnitude
/// more. On the virtual rig (seed 3, pan moving at 30 deg/s over 25 deg, a harness with the true
/// camera and axes) the travel read by the poses' rotations was 0.010-0.049 % short, by the
/// corners' bearing 0.002 %. `rms_px` receives the corners' RMS there.
/// Nullopt when the solve fails or the board would be behind the camera.
std::optional<PanTilt> anglesFromCorners(const PanTiltKinematics& motors,
                                         const Eigen::Isometry3d& color_from_front,
                                         const PinholeCamera& camera,
                                         const Eigen::Isometry3d& world_from_board,
                                         const std::vector<cv::Point3f>& points,
                                         const std::vector<cv::Point2f>& corners,
                                         const PanTilt& start, double* rms_px = nullptr);

/// The same physical rig with world re-defined as the front frame at commanded (0, 0): axes
/// re-expressed and offsets folded in. `world_from_new_world` receives the change of frame
/// (old world from new world), to carry other world-frame quantities along.
PanTiltKinematics toCommandedZeroGauge(const PanTiltKinematics& k,
                                       Eigen::Isometry3d* world_from_new_world = nullptr);

}  // namespace air

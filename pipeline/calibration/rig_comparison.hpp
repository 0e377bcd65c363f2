#pragma once
// How far a calibrated rig is from a known true one (the virtual rig's scene), in the figures
// issue targets are stated in. The truth is first re-expressed in the calibration's gauge (world
// = front frame at commanded 0, see motor_axis_calibration.hpp), so only observable differences
// count.
#include <string>
#include <utility>
#include <vector>

#include "rig/rig_calibration.hpp"

namespace air {

struct RigErrors {
  // motors
  double pan_direction_deg = 0, tilt_direction_deg = 0;
  double pan_point_mm = 0, tilt_point_mm = 0;
  double pan_gain_pct = 0, tilt_gain_pct = 0;
  /// Each axis's wobble (MotorAxis::wobbleVector: its size and tilt direction) against the
  /// truth's: the length of the difference (deg).
  double pan_wobble_deg = 0, tilt_wobble_deg = 0;
  /// The servo model: hysteresis (dead band and backlash) and lag.
  double pan_hysteresis_deg = 0, tilt_hysteresis_deg = 0;
  /// The gears' backlash alone (the hysteresis less the dead band's shortfall x 2).
  double pan_backlash_deg = 0, tilt_backlash_deg = 0;
  /// Where the live loop believes the platform is while it moves at full speed, against where it
  /// is (degrees RMS): filled by the virtual rig, which has the true servos to drive
  /// (sim::believedAngleErrorDeg); negative when not known, and then left out of table().
  double pan_believed_full_speed_deg = -1.0, tilt_believed_full_speed_deg = -1.0;
  double pan_lag_ms = 0, tilt_lag_ms = 0;
  /// Servo offsets: true offsets relative to the gauge (always 0 in it); kept for reports.
  double pan_offset_deg = 0, tilt_offset_deg = 0;
  // rear camera
  double rear_rotation_deg = 0, rear_translation_mm = 0;
  // projector
  double projector_fx_pct = 0, projector_fy_pct = 0;
  double projector_cx_px = 0, projector_cy_px = 0;
  double projector_rotation_deg = 0, projector_translation_mm = 0;
  /// The projector's rays in the front frame (its lens and its rotation together), RMS angle over
  /// its image in pixels at its focal length. With the projector's lens shift a principal-point
  /// error and a rotation make up for each other (cy 4 px off with a 0.13 deg turn are one ray
  /// bundle to first order): this is the figure of the two together.
  double projector_rays_px = 0;
  // front color camera
  double front_fx_pct = 0, front_fy_pct = 0, front_cx_px = 0, front_cy_px = 0;
  // front depth camera and its depth-to-colour transform
  double front_depth_fx_pct = 0, front_depth_fy_pct = 0;
  double front_depth_cx_px = 0, front_depth_cy_px = 0;
  double front_cfd_rotation_deg = 0, front_cfd_translation_mm = 0;
  /// The front colour camera's rays in the depth frame (its lens and color_from_depth's rotation
  /// together), as projector_rays_px: what every step that lifts a colour pixel with depth (the
  /// projector's corners) inherits. A colour principal-point error that color_from_depth's
  /// rotation takes up (the two were fitted from the same colour images) cancels in it.
  double front_color_rays_px = 0;
  /// Registration, which no choice of frame can flatter: a depth reading (a pixel of the front
  /// depth image and its depth, 1, 2 and 3 m over the whole image, each rig's depth correction
  /// applied) mapped by each rig into the front colour image (its depth lens, color_from_depth
  /// and colour lens) and into the projector (its depth lens, front_from_projector and projector
  /// lens); RMS of the two rigs' pixels' distance (colour px; projector px, readings the projector
  /// lights). The rays figures above compare directions in each rig's own depth frame, so a depth
  /// lens whose principal point is off (its frame turned a little, every part calibrated in it
  /// turned alike, nothing wrong on any surface) counts there and not here: what the live loop
  /// draws on a sensed surface depends on these.
  double front_registration_px = 0;
  double projector_registration_px = 0;
  /// The front depth correction against the true range bias, RMS over 0.9-2.3 m (the
  /// calibration's boards), less the least-squares line of the difference (a constant and a
  /// slope stay in the intrinsics and color_from_depth by design). No correction counts as zero.
  double front_depth_correction_mm = 0;
  // rear RGB-D camera's models
  double rear_color_fx_pct = 0, rear_color_fy_pct = 0;
  double rear_depth_fx_pct = 0, rear_depth_fy_pct = 0;
  double rear_cfd_rotation_deg = 0, rear_cfd_translation_mm = 0;
  /// End to end: points on a wall `wall_distance` m ahead of the projector, at pan/tilt over the
  /// working range, mapped into the projector image by both rigs (the calibrated rig given them as
  /// it perceives the world, believedFromTrueWorld): max and RMS pixel distance.
  double end_to_end_max_px = 0, end_to_end_rms_px = 0;
  int end_to_end_samples = 0;
  /// The same end to end error with one part of the chain calibrated and the rest true, to show
  /// where it comes from: `motors` the axes and the servo model, `projector` the projector's
  /// intrinsics and front_from_projector. Max over the same samples; the two need not add up.
  double end_to_end_motors_max_px = 0, end_to_end_projector_max_px = 0;

  /// Name (with unit) -> value, in a fixed order, for tables and JSON.
  std::vector<std::pair<std::string, double>> table() const;
};

/// The platform poses the rig is calibrated for: the motor sweeps' range (extrapolating a gain
/// error beyond the sweep grows linearly with the angle).
struct WorkingRange {
  double pan_min_deg = -30, pan_max_deg = 30, tilt_min_deg = -20, tilt_max_deg = 20;
  double step_deg = 5;
  double wall_distance = 2.0;
};

/// The truth in the commanded-zero gauge (world re-defined, offsets folded into the axes).
RigCalibration inCommandedZeroGauge(const RigCalibration& truth);

/// The RMS (mm) over [z0, z1] of the difference of two depth corrections less its least-squares
/// line.
double depthCorrectionDifferenceMm(const DepthCorrection& a, const DepthCorrection& b, double z0,
                                   double z1);

/// Where a calibrated rig believes a point of the true world is, as a rigid map: its world is its
/// front depth camera's frame at commanded pan = tilt = 0 (the calibration's gauge), so a point
/// it senses there is one that camera sees. The depth readings of a grid over the depth image at
/// 1, 2 and 3 m, unprojected by each rig's depth model (lens and depth correction), give pairs of
/// points; the rigid transform that best maps the true ones onto the calibrated rig's (least
/// squares, Umeyama) is returned: believed world <- true world (`truth` in the commanded-zero
/// gauge, inCommandedZeroGauge). A depth principal point off turns it (0.004-0.017 deg over the
/// virtual rig's seeds 1-5, a shift of 0.1-0.5 mm with it), which no surface shows (the rig draws
/// what it sees, in the frame it sees it in) but which a point given in the true world and handed
/// to the rig as it is would carry (0.6 mm at 2 m for 0.017 deg). The evaluation
/// hands its eye and screen over through this, and the end to end below compares through it.
Eigen::Isometry3d believedFromTrueWorld(const RigCalibration& estimate,
                                        const RigCalibration& truth_in_gauge);

RigErrors compareRigs(const RigCalibration& estimate, const RigCalibration& truth,
                      const WorkingRange& range = {});

/// One camera-model quantity as the device claimed it (factory), as calibrated (estimate) and as
/// it is (truth): the report's "models" table.
struct ModelRow {
  std::string name;  ///< with unit, e.g. "front depth fx (px)"
  double factory = 0, estimate = 0, truth = 0;
};

/// Every intrinsic of both RGB-D cameras (focal lengths, principal points, k1, k2) and their
/// color_from_depth (translation in mm; rotation as the angle from the truth, deg).
std::vector<ModelRow> compareModels(const RigCalibration& factory, const RigCalibration& estimate,
                                    const RigCalibration& truth);

/// How far a camera model's rays are from the truth's over its image (every 40 px), after the
/// rotation that best aligns them (extrinsics take up a common rotation of a camera): RMS angle in
/// pixels at the truth's focal length. The measure of a lens model whose principal point trades
/// against its other terms.
double cameraRaysPx(const PinholeCamera& estimate, const PinholeCamera& truth);

/// A camera, a projector and the transform between them: what a Gray-code calibration finds.
struct CameraProjectorPair {
  PinholeCamera camera;
  PinholeCamera projector;
  Eigen::Isometry3d camera_from_projector = Eigen::Isometry3d::Identity();  ///< metres
};

/// The Gray-code figures against a known truth, in the units of the targets.
struct CameraProjectorErrors {
  double projector_fx_pct = 0, projector_fy_pct = 0, projector_cx_px = 0, projector_cy_px = 0;
  double projector_rotation_deg = 0, projector_translation_mm = 0;  ///< camera_from_projector
  double projector_rays_px = 0;  ///< as RigErrors's, in the camera's frame
  double camera_fx_pct = 0, camera_fy_pct = 0, camera_cx_px = 0, camera_cy_px = 0;

  /// Name (with unit) -> value, in a fixed order; projector keys as RigErrors::table() names
  /// them.
  std::vector<std::pair<std::string, double>> table() const;
};

CameraProjectorErrors compareCameraProjector(const CameraProjectorPair& estimate,
                                             const CameraProjectorPair& truth);

}  // namespace air

#pragma once
// Rear-camera calibration (paper eq. 2): the platform is turned so that the front camera's view
// overlaps the rear camera's; boards seen by both at once tie the rear camera to world through
// the calibrated motors: P_world = T_rear->world P_rear = R(beta) R(alpha) P_front. All
// placements are refined jointly (world_from_rear and every board pose) over both cameras'
// corner reprojection errors.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "ports/frames.hpp"
#include "rig/pan_tilt_kinematics.hpp"

namespace air {

struct SharedBoardView {
  std::string label;
  PanTilt commanded;                       ///< platform angles when captured
  std::vector<cv::Point3f> object_points;  ///< board frame
  std::vector<cv::Point2f> front_points;   ///< in the front color image, parallel to object_points
  std::vector<cv::Point2f> rear_points;    ///< in the rear color image, parallel to object_points
};

struct RearCalibrationResult {
  Eigen::Isometry3d world_from_rear = Eigen::Isometry3d::Identity();  ///< rear depth frame
  double front_rms_px = 0.0;
  double rear_rms_px = 0.0;
  std::vector<double> per_view_rms_px;  ///< both cameras together, parallel to the views
  std::vector<Eigen::Isometry3d> world_from_board;
};

/// Throws InvalidInput when no view has the board in both cameras.
RearCalibrationResult calibrateRearCamera(const std::vector<SharedBoardView>& views,
                                          const PanTiltKinematics& motors,
                                          const RgbdIntrinsics& front, const RgbdIntrinsics& rear);

}  // namespace air

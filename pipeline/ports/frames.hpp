#pragma once
// What the devices deliver. Depth is float metres (0 = no measurement), color is 8-bit BGR.
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "geometry/depth_correction.hpp"
#include "geometry/pinhole_camera.hpp"
#include "ports/clock.hpp"

namespace air {

/// Intrinsics and extrinsics of one RGB-D camera. Its reference frame is the depth camera's.
struct RgbdIntrinsics {
  PinholeCamera depth;
  PinholeCamera color;
  Eigen::Isometry3d color_from_depth = Eigen::Isometry3d::Identity();
  /// The depth camera's range-dependent bias, taken out of every depth frame the pipeline reads
  /// (estimated by the depth-colour calibration; a factory model has none).
  DepthCorrection depth_correction;
};

struct RgbdFrame {
  std::uint64_t sequence = 0;  ///< counts frames of this source from 0
  Timestamp depth_time = 0;    ///< capture time of the depth image
  Timestamp color_time = 0;    ///< capture time of the color image
  cv::Mat depth;               ///< CV_32FC1, metres along z; 0 where invalid; may be empty
  cv::Mat color;               ///< CV_8UC3, BGR; may be empty
  /// The depth camera's own near-infrared amplitude image, at the depth image's pixels (CV_8UC1);
  /// empty where the device gives none with its depth (a structured-light camera's infrared is
  /// its dot pattern). A time-of-flight camera's is what calibrates its lens: a chessboard shows
  /// in it (calibration/depth_color_calibration.hpp).
  cv::Mat ir;
};

/// Commanded pan and tilt (radians) at a time. Hobby servos give no feedback: this is what was
/// commanded, and the calibrated motor model maps it to the true angle.
struct MotorReading {
  Timestamp time = 0;
  double pan = 0.0;
  double tilt = 0.0;
  bool moving = false;  ///< still travelling towards the last command (as far as the driver knows)
  /// The sign of each axis's last motion as sent (+1 towards larger angles, -1 towards smaller,
  /// 0 none yet): the side the platform came from, which decides where a servo with backlash
  /// and a dead band comes to rest (MotorAxis::hysteresis).
  int pan_direction = 0;
  int tilt_direction = 0;
  /// How many moves the driver has sent each axis (a command that changed its target): while
  /// the count stands, the axis rests at one stop, wherever in its dead band that stopped it.
  /// -1 where the source does not count them (a recording).
  int pan_moves = -1;
  int tilt_moves = -1;
};

}  // namespace air

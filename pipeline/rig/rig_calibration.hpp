#pragma once
// Everything rig.yaml stores (design.md §4), loaded and saved with OpenCV FileStorage YAML so
// OpenCV tools read its matrices. Loading validates and names the offending field; saving is
// atomic (temp file, then rename) and keeps the previous file as `<name>.bak`.
#include <Eigen/Geometry>
#include <map>
#include <string>

#include "ports/frames.hpp"
#include "rig/pan_tilt_kinematics.hpp"

namespace air {

struct RigCalibration {
  static constexpr int kFormatVersion = 1;

  RgbdIntrinsics front;  ///< front RGB-D camera; the "front" frame is its depth camera
  RgbdIntrinsics rear;   ///< rear RGB-D camera (user tracking); its frame is its depth camera
  PinholeCamera projector;
  PanTiltKinematics motors;
  Eigen::Isometry3d front_from_projector = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d world_from_rear = Eigen::Isometry3d::Identity();
  Eigen::Vector3d world_up = Eigen::Vector3d(0, -1, 0);  ///< unit, in world
  /// Residual figures each calibration step reached, e.g. "projector_rms_px" -> 0.21.
  std::map<std::string, double> residuals;
  /// Where these values come from, e.g. "virtual rig truth (scene living_room)".
  std::string source;

  Eigen::Isometry3d worldFromFront(double pan, double tilt) const {
    return motors.worldFromFront(pan, tilt);
  }
  Eigen::Isometry3d worldFromProjector(double pan, double tilt) const {
    return motors.worldFromFront(pan, tilt) * front_from_projector;
  }
  Eigen::Isometry3d worldFromFrontColor(double pan, double tilt) const {
    return worldFromFront(pan, tilt) * front.color_from_depth.inverse();
  }

  /// Empty when valid; otherwise "field: reason" for the first problem found.
  std::string invalidReason() const;

  /// Throws FileError naming the file and field (missing, wrong type, invalid, newer version).
  static RigCalibration load(const std::string& path);
  /// Atomic save; an existing file is kept as path + ".bak". Throws FileError on failure, and
  /// InvalidInput (writing nothing) when the calibration is invalid.
  void save(const std::string& path) const;
};

}  // namespace air

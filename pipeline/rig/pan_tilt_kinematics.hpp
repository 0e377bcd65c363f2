#pragma once
// The kinematic chain of the pan/tilt platform (paper eq. 1, design.md §4).
//
// World is the front camera's frame at pan = tilt = 0. Both axes are given in world at that zero
// pose. With ChainOrder::PanOuter (the default, what a pan servo on the base carrying a tilt servo
// gives) the pan axis is fixed in world and the tilt axis rides on the pan link:
//     world_from_front(pan, tilt) = M_pan(pan) * M_tilt(tilt).
// ChainOrder::TiltOuter is the other build (tilt servo on the base):
//     world_from_front(pan, tilt) = M_tilt(tilt) * M_pan(pan),
// which, with both axes through the camera centre, gain 1 and offset 0, is the paper's eq. 1
// literally: P_world = R(beta) R(alpha) P_front.
#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "ports/frames.hpp"
#include "rig/motor_axis.hpp"

namespace air {

enum class ChainOrder { PanOuter, TiltOuter };

const char* toString(ChainOrder order);
std::optional<ChainOrder> chainOrderFromString(const std::string& s);

struct PanTilt {
  double pan = 0.0;   ///< commanded, radians
  double tilt = 0.0;  ///< commanded, radians
};

struct PanTiltKinematics {
  MotorAxis pan = MotorAxis::pure(Eigen::Vector3d(0, -1, 0));  ///< about "up" (y is down)
  MotorAxis tilt = MotorAxis::pure(Eigen::Vector3d(1, 0, 0));
  ChainOrder order = ChainOrder::PanOuter;

  Eigen::Isometry3d worldFromFront(double pan_cmd, double tilt_cmd) const;
  Eigen::Isometry3d worldFromFront(const PanTilt& a) const { return worldFromFront(a.pan, a.tilt); }
  /// Where the platform stands for a reading, in commanded units: each axis's
  /// MotorAxis::restingCommand for the direction it came from (the reading's own angles when
  /// the axes have no hysteresis).
  PanTilt resting(const MotorReading& reading) const {
    return {pan.restingCommand(reading.pan, reading.pan_direction),
            tilt.restingCommand(reading.tilt, reading.tilt_direction)};
  }

  /// Inverse kinematics of the orientation: the commanded angles whose world_from_front has the
  /// rotation of `world_from_front` (its translation follows from the axes). nullopt when that
  /// rotation is not reachable by the two axes (residual above `tolerance` radians).
  std::optional<PanTilt> anglesFor(const Eigen::Matrix3d& world_from_front,
                                   double tolerance = 1e-6) const;

  /// Commanded angles that point the front camera's optical axis (+z) at `target` (world),
  /// accounting for axis offsets. nullopt when no solution is found.
  std::optional<PanTilt> anglesToLookAt(const Eigen::Vector3d& target) const;
};

}  // namespace air

#include "rig/motor_axis.hpp"

#include <cmath>

#include "geometry/axis_rotation.hpp"

namespace air {

Eigen::Isometry3d MotorAxis::motion(double commanded) const {
  return rotationAboutLine(direction, point, trueAngle(commanded));
}

std::string MotorAxis::invalidReason() const {
  if (!direction.allFinite() || std::abs(direction.norm() - 1.0) > 1e-6)
    return "direction must be a unit vector";
  if (!point.allFinite()) return "point must be finite";
  if (!std::isfinite(gain) || std::abs(gain) < 0.5 || std::abs(gain) > 2.0)
    return "gain must be between 0.5 and 2 in magnitude";
  if (!std::isfinite(offset)) return "offset must be finite";
  return {};
}

MotorAxis MotorAxis::pure(const Eigen::Vector3d& unit_direction) {
  MotorAxis a;
  a.direction = unit_direction;
  return a;
}

}  // namespace air

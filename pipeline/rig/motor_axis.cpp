#include "rig/motor_axis.hpp"

#include <algorithm>
#include <cmath>

#include "geometry/axis_rotation.hpp"

namespace air {

Eigen::Isometry3d MotorAxis::motion(double commanded) const {
  const double angle = trueAngle(commanded);
  Eigen::Isometry3d turn = rotationAboutLine(direction, point, angle);
  if (wobble == 0.0) return turn;
  // Fixed to the base, as a bearing's play is.
  return turn * rotationAboutLine(wobbleAcross(), point, wobble * std::sin(angle));
}

Eigen::Vector3d MotorAxis::defaultAcross(const Eigen::Vector3d& d) {
  Eigen::Vector3d across = d.cross(Eigen::Vector3d::UnitX());
  if (across.norm() < 0.1) across = d.cross(Eigen::Vector3d::UnitZ());
  return across.normalized();
}

Eigen::Vector3d MotorAxis::wobbleAcross() const {
  const Eigen::Vector3d d = direction.normalized();
  const Eigen::Vector3d a0 = defaultAcross(d);
  return std::cos(wobble_phase) * a0 + std::sin(wobble_phase) * d.cross(a0);
}

void MotorAxis::setWobbleVector(const Eigen::Vector3d& v) {
  const Eigen::Vector3d d = direction.normalized();
  const Eigen::Vector3d a0 = defaultAcross(d);
  const double c = v.dot(a0);
  const double s = v.dot(d.cross(a0));
  wobble = std::hypot(c, s);
  wobble_phase = wobble > 0.0 ? std::atan2(s, c) : 0.0;
}

double MotorAxis::followingCommand(double sent, int moving_direction, double start, int previous,
                                   double target) const {
  if (moving_direction == 0) return sent;
  const double e = moving_direction > 0 ? 1.0 : -1.0;
  double out = sent - e * 0.5 * hysteresis;  // on the way it came: as it rests
  if (previous != 0 && (previous > 0) != (moving_direction > 0)) {
    const double rest = start + e * 0.5 * hysteresis;  // where it stood, come from the other side
    const double moving = sent + e * (shortfall - 0.5 * backlash());
    out = e > 0.0 ? std::max(rest, moving) : std::min(rest, moving);
  }
  if (std::isfinite(target)) {
    const double stop = target - e * 0.5 * hysteresis;
    out = e > 0.0 ? std::min(out, stop) : std::max(out, stop);
  }
  return out;
}

std::string MotorAxis::invalidReason() const {
  if (!direction.allFinite() || std::abs(direction.norm() - 1.0) > 1e-6)
    return "direction must be a unit vector";
  if (!point.allFinite()) return "point must be finite";
  if (!std::isfinite(gain) || std::abs(gain) < 0.5 || std::abs(gain) > 2.0)
    return "gain must be between 0.5 and 2 in magnitude";
  if (!std::isfinite(offset)) return "offset must be finite";
  // A hobby servo's dead band and backlash together are a degree or two; 10 deg is a fault.
  if (!std::isfinite(hysteresis) || hysteresis < 0.0 || hysteresis > 0.1745)
    return "hysteresis must be between 0 and 10 deg";
  if (!std::isfinite(shortfall) || shortfall < 0.0 || 2.0 * shortfall > hysteresis + 1e-12)
    return "shortfall must be between 0 and half the hysteresis";
  if (!std::isfinite(lag_s) || lag_s < 0.0 || lag_s > 1.0) return "lag_s must be between 0 and 1 s";
  if (!std::isfinite(wobble) || std::abs(wobble) > 0.0873) return "wobble must be within 5 deg";
  if (!std::isfinite(wobble_phase)) return "wobble_phase must be finite";
  return {};
}

MotorAxis MotorAxis::pure(const Eigen::Vector3d& unit_direction) {
  MotorAxis a;
  a.direction = unit_direction;
  return a;
}

}  // namespace air

#include "rig/pan_tilt_kinematics.hpp"

#include <cmath>

#include "geometry/axis_rotation.hpp"
#include "geometry/pose.hpp"

namespace air {

const char* toString(ChainOrder order) {
  return order == ChainOrder::PanOuter ? "pan_outer" : "tilt_outer";
}

std::optional<ChainOrder> chainOrderFromString(const std::string& s) {
  if (s == "pan_outer") return ChainOrder::PanOuter;
  if (s == "tilt_outer") return ChainOrder::TiltOuter;
  return std::nullopt;
}

Eigen::Isometry3d PanTiltKinematics::worldFromFront(double pan_cmd, double tilt_cmd) const {
  if (order == ChainOrder::PanOuter) return pan.motion(pan_cmd) * tilt.motion(tilt_cmd);
  return tilt.motion(tilt_cmd) * pan.motion(pan_cmd);
}

namespace {

Eigen::Vector3d anyPerpendicular(const Eigen::Vector3d& a) {
  const Eigen::Vector3d helper =
      std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return a.cross(helper).normalized();
}

double wrapAngle(double a) {
  return std::atan2(std::sin(a), std::cos(a));
}

}  // namespace

std::optional<PanTilt> PanTiltKinematics::anglesFor(const Eigen::Matrix3d& r,
                                                    double tolerance) const {
  // Paden-Kahan subproblem 2, solved as two subproblems 1: the inner axis is invariant under its
  // own rotation, so the outer angle follows from where the inner axis went.
  const bool pan_outer = order == ChainOrder::PanOuter;
  const MotorAxis& outer = pan_outer ? pan : tilt;
  const MotorAxis& inner = pan_outer ? tilt : pan;
  const double outer_true = angleAboutAxis(outer.direction, inner.direction, r * inner.direction);
  const Eigen::Matrix3d inner_rotation = rotationAboutAxis(outer.direction, -outer_true) * r;
  const Eigen::Vector3d v = anyPerpendicular(inner.direction);
  const double inner_true = angleAboutAxis(inner.direction, v, inner_rotation * v);
  const Eigen::Matrix3d reached = rotationAboutAxis(outer.direction, outer_true) *
                                  rotationAboutAxis(inner.direction, inner_true);
  if (rotationAngleBetween(reached, r) > tolerance) return std::nullopt;
  const double outer_cmd = outer.commandedAngle(outer_true);
  const double inner_cmd = inner.commandedAngle(inner_true);
  return pan_outer ? PanTilt{outer_cmd, inner_cmd} : PanTilt{inner_cmd, outer_cmd};
}

std::optional<PanTilt> PanTiltKinematics::anglesToLookAt(const Eigen::Vector3d& target) const {
  // Gauss-Newton on the target's normalised image coordinates in the front camera.
  Eigen::Vector2d x(0.0, 0.0);
  auto residual = [&](const Eigen::Vector2d& a, bool* behind) {
    const Eigen::Vector3d q = worldFromFront(a.x(), a.y()).inverse() * target;
    if (behind) *behind = q.z() <= 0.0;
    return Eigen::Vector2d(q.x() / std::abs(q.z()), q.y() / std::abs(q.z()));
  };
  for (int it = 0; it < 60; ++it) {
    bool behind = false;
    const Eigen::Vector2d f = residual(x, &behind);
    if (!behind && f.norm() < 1e-13) return PanTilt{wrapAngle(x.x()), wrapAngle(x.y())};
    const double h = 1e-7;
    Eigen::Matrix2d j;
    j.col(0) = (residual(x + Eigen::Vector2d(h, 0), nullptr) - f) / h;
    j.col(1) = (residual(x + Eigen::Vector2d(0, h), nullptr) - f) / h;
    if (std::abs(j.determinant()) < 1e-12) return std::nullopt;
    Eigen::Vector2d step = j.inverse() * f;
    if (behind) step = Eigen::Vector2d(kPi / 2, 0.0);  // turn round first
    const double max_step = 0.5;
    if (step.norm() > max_step) step *= max_step / step.norm();
    x -= step;
  }
  return std::nullopt;
}

}  // namespace air

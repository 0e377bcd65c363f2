#include "geometry/axis_rotation.hpp"

#include <cmath>

namespace air {

Eigen::Matrix3d rotationAboutAxis(const Eigen::Vector3d& unit_axis, double theta) {
  const double x = unit_axis.x();
  const double y = unit_axis.y();
  const double z = unit_axis.z();
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  const double v = 1.0 - c;
  Eigen::Matrix3d r;
  r << c + x * x * v, x * y * v - z * s, x * z * v + y * s,  //
      y * x * v + z * s, c + y * y * v, y * z * v - x * s,   //
      z * x * v - y * s, z * y * v + x * s, c + z * z * v;
  return r;
}

Eigen::Isometry3d rotationAboutLine(const Eigen::Vector3d& unit_axis, const Eigen::Vector3d& point,
                                    double theta) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const Eigen::Matrix3d r = rotationAboutAxis(unit_axis, theta);
  t.linear() = r;
  t.translation() = point - r * point;
  return t;
}

double angleAboutAxis(const Eigen::Vector3d& unit_axis, const Eigen::Vector3d& from,
                      const Eigen::Vector3d& to) {
  const Eigen::Vector3d u = from - unit_axis * unit_axis.dot(from);
  const Eigen::Vector3d w = to - unit_axis * unit_axis.dot(to);
  return std::atan2(unit_axis.dot(u.cross(w)), u.dot(w));
}

}  // namespace air

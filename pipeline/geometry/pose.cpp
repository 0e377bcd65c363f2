#include "geometry/pose.hpp"

#include <algorithm>
#include <cmath>

namespace air {

double rotationAngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

Eigen::Isometry3d poseFromRotationVector(const Eigen::Vector3d& rvec, const Eigen::Vector3d& t) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  const double angle = rvec.norm();
  if (angle > 0.0) pose.linear() = Eigen::AngleAxisd(angle, rvec / angle).toRotationMatrix();
  pose.translation() = t;
  return pose;
}

Eigen::Vector3d rotationVectorOf(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.axis() * aa.angle();
}

Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                         const Eigen::Vector3d& down) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = down.cross(z);
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX().cross(z);
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = x;
  t.linear().col(1) = y;
  t.linear().col(2) = z;
  t.translation() = eye;
  return t;
}

Eigen::Matrix3d rotationFromEulerDegrees(const Eigen::Vector3d& xyz_degrees) {
  return (Eigen::AngleAxisd(degToRad(xyz_degrees.z()), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(degToRad(xyz_degrees.y()), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(degToRad(xyz_degrees.x()), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

cv::Matx44d toCv(const Eigen::Isometry3d& t) {
  cv::Matx44d m;
  const Eigen::Matrix4d e = t.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = e(r, c);
  return m;
}

Eigen::Isometry3d fromCv(const cv::Matx44d& m) {
  Eigen::Matrix4d e;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) e(r, c) = m(r, c);
  Eigen::Isometry3d t;
  t.matrix() = e;
  return t;
}

Eigen::Isometry3d orthonormalized(const Eigen::Isometry3d& t) {
  Eigen::Isometry3d out = t;
  out.linear() = Eigen::Quaterniond(t.linear()).normalized().toRotationMatrix();
  return out;
}

}  // namespace air

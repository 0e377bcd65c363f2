#pragma once
// Rigid transforms are Eigen::Isometry3d named for what they map: p_a = a_from_b * p_b.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace air {

/// Angle of the rotation between two rotation matrices, radians in [0, pi].
double rotationAngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

/// Builds a transform from a rotation vector (Rodrigues, radians) and a translation (metres).
Eigen::Isometry3d poseFromRotationVector(const Eigen::Vector3d& rvec, const Eigen::Vector3d& t);

/// Rotation vector (axis * angle) of a rotation matrix.
Eigen::Vector3d rotationVectorOf(const Eigen::Matrix3d& r);

/// Transform whose z axis points from `eye` to `target`, with its y axis as close as possible to
/// `down` (OpenCV camera convention: x right, y down, z forward). Returns world_from_camera.
Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                         const Eigen::Vector3d& down = Eigen::Vector3d(0, 1, 0));

/// Rotation from roll-pitch-yaw given in degrees about x, y, z (applied z * y * x).
Eigen::Matrix3d rotationFromEulerDegrees(const Eigen::Vector3d& xyz_degrees);

cv::Matx44d toCv(const Eigen::Isometry3d& t);
Eigen::Isometry3d fromCv(const cv::Matx44d& m);

/// Re-orthonormalises the rotation part (after reading from a file with limited precision).
Eigen::Isometry3d orthonormalized(const Eigen::Isometry3d& t);

constexpr double kPi = 3.14159265358979323846;
constexpr double degToRad(double d) {
  return d * kPi / 180.0;
}
constexpr double radToDeg(double r) {
  return r * 180.0 / kPi;
}

}  // namespace air

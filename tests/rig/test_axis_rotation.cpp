#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "geometry/axis_rotation.hpp"
#include "geometry/pose.hpp"

namespace air {
namespace {

// The paper's matrix against OpenCV's Rodrigues, an independent implementation.
TEST(AxisRotation, MatchesOpenCvRodrigues) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const double theta = 3.0 * u(rng);
    cv::Matx33d ref;
    cv::Rodrigues(cv::Vec3d(axis.x() * theta, axis.y() * theta, axis.z() * theta), ref);
    const Eigen::Matrix3d r = rotationAboutAxis(axis, theta);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) EXPECT_NEAR(r(a, b), ref(a, b), 1e-12);  // rounding only
  }
}

TEST(AxisRotation, LineRotationFixesPointsOnTheLine) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.1, -1.0, 0.05).normalized();
  const Eigen::Vector3d point(0.02, 0.1, -0.03);
  const Eigen::Isometry3d m = rotationAboutLine(axis, point, 0.7);
  EXPECT_LT((m * (point + 0.37 * axis) - (point + 0.37 * axis)).norm(), 1e-14);
  // A point off the line keeps its distance to the line.
  const Eigen::Vector3d q(1.0, 0.5, 2.0);
  const auto dist = [&](const Eigen::Vector3d& x) { return (x - point).cross(axis).norm(); };
  EXPECT_NEAR(dist(m * q), dist(q), 1e-12);
}

TEST(AxisRotation, AngleAboutAxisInvertsTheRotation) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, 0.9, -0.2).normalized();
  const Eigen::Vector3d v(0.4, -0.1, 1.0);
  for (double theta : {-3.0, -1.2, 0.0, 0.5, 2.9}) {
    EXPECT_NEAR(angleAboutAxis(axis, v, rotationAboutAxis(axis, theta) * v), theta, 1e-12);
  }
}

TEST(Pose, LookAtPointsZAtTarget) {
  const Eigen::Isometry3d t = lookAt({1, 2, 3}, {4, 2, 7});
  EXPECT_LT(((t.linear().col(2)) - Eigen::Vector3d(3, 0, 4) / 5.0).norm(), 1e-12);
  EXPECT_NEAR(t.linear().determinant(), 1.0, 1e-12);
  EXPECT_GT(t.linear().col(1).dot(Eigen::Vector3d(0, 1, 0)), 0.99);  // y stays "down"
}

}  // namespace
}  // namespace air

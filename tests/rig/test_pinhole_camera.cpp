#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "geometry/pinhole_camera.hpp"

namespace air {
namespace {

PinholeCamera distortedCamera(int coefficients) {
  PinholeCamera c;
  c.width = 1920;
  c.height = 1080;
  c.fx = 1050.0;
  c.fy = 1052.0;
  c.cx = 955.0;
  c.cy = 545.0;
  const double all[8] = {0.08, -0.21, 0.0011, -0.0007, 0.09, 0.01, -0.02, 0.005};
  c.dist.assign(all, all + coefficients);
  return c;
}

// Projection against cv::projectPoints, for each size of OpenCV's distortion vector.
TEST(PinholeCamera, ProjectMatchesOpenCv) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n : {0, 4, 5, 8}) {
    const PinholeCamera cam = distortedCamera(n);
    std::vector<cv::Point3d> pts;
    for (int i = 0; i < 100; ++i) pts.emplace_back(0.8 * u(rng), 0.5 * u(rng), 1.0 + u(rng) * 0.5);
    std::vector<cv::Point2d> ref;
    cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cam.cameraMatrix(),
                      cam.distCoeffs(), ref);
    for (size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector2d p = cam.project({pts[i].x, pts[i].y, pts[i].z});
      EXPECT_NEAR(p.x(), ref[i].x, 1e-9) << "coefficients " << n;  // double rounding only
      EXPECT_NEAR(p.y(), ref[i].y, 1e-9) << "coefficients " << n;
    }
  }
}

// Unprojection inverts projection far tighter than cv::undistortPoints' default 5 iterations.
TEST(PinholeCamera, UnprojectInvertsProject) {
  const PinholeCamera cam = distortedCamera(5);
  for (double x = -0.8; x <= 0.8; x += 0.1) {
    for (double y = -0.45; y <= 0.45; y += 0.05) {
      const Eigen::Vector3d p(x, y, 1.0);
      const Eigen::Vector3d back = cam.unproject(cam.project(p * 2.0), 2.0);
      EXPECT_LT((back - p * 2.0).norm(), 1e-9);
    }
  }
}

TEST(PinholeCamera, UndistortPixelAgreesWithOpenCv) {
  const PinholeCamera cam = distortedCamera(5);
  std::vector<cv::Point2d> in = {{100, 100}, {960, 540}, {1800, 1000}, {400, 900}};
  std::vector<cv::Point2d> ref;
  cv::undistortPoints(
      in, ref, cam.cameraMatrix(), cam.distCoeffs(), cv::noArray(), cam.cameraMatrix(),
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-14));
  for (size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector2d p = cam.undistortPixel({in[i].x, in[i].y});
    // OpenCV iterates a fixed-point scheme; at 100 iterations it agrees to ~1e-6 px.
    EXPECT_NEAR(p.x(), ref[i].x, 1e-5);
    EXPECT_NEAR(p.y(), ref[i].y, 1e-5);
  }
}

TEST(PinholeCamera, InvalidFieldsAreNamed) {
  PinholeCamera c = distortedCamera(5);
  EXPECT_TRUE(c.invalidReason().empty());
  c.fx = -1;
  EXPECT_NE(c.invalidReason().find("fx"), std::string::npos);
  c = distortedCamera(5);
  c.dist.resize(3);
  EXPECT_NE(c.invalidReason().find("distortion_coefficients"), std::string::npos);
}

TEST(PinholeCamera, ScaledKeepsRaysThroughPixelCorners) {
  const PinholeCamera c = PinholeCamera::fromFov(640, 480, 60.0);
  const PinholeCamera h = c.scaled(0.5);
  // The top-left pixel corner (-0.5, -0.5) sees the same ray at both resolutions.
  EXPECT_LT((c.rayThrough({-0.5, -0.5}) - h.rayThrough({-0.5, -0.5})).norm(), 1e-12);
}

}  // namespace
}  // namespace air

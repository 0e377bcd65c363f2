#pragma once
// Synthetic depth images with exact answers for the surface stage's unit tests.
#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <opencv2/core.hpp>

#include "../common/kinect_cameras.hpp"
#include "geometry/pinhole_camera.hpp"

namespace air::test {

/// A Kinect v2 depth camera with its typical factory distortion (as the virtual rig's).
inline PinholeCamera kinectV2Camera() {
  return air::test::kinectV2DepthCamera();
}

/// Depth (z) where each pixel's ray, distortion included, meets the plane n . p = d; 0 where it
/// does not (behind the camera).
inline cv::Mat planeDepth(const PinholeCamera& camera, const Eigen::Vector3d& n, double d) {
  cv::Mat z(camera.height, camera.width, CV_32FC1, cv::Scalar(0));
  for (int v = 0; v < camera.height; ++v)
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3d ray = camera.rayThrough(Eigen::Vector2d(u, v));
      const double t = d / n.dot(ray);
      if (t > 0) z.at<float>(v, u) = static_cast<float>(t);
    }
  return z;
}

/// Depth of a surface given as a function of the ray (z = 1 scaled) per pixel.
inline cv::Mat surfaceDepth(const PinholeCamera& camera,
                            const std::function<double(const Eigen::Vector3d&)>& depth_of_ray) {
  cv::Mat z(camera.height, camera.width, CV_32FC1, cv::Scalar(0));
  for (int v = 0; v < camera.height; ++v)
    for (int u = 0; u < camera.width; ++u)
      z.at<float>(v, u) =
          static_cast<float>(depth_of_ray(camera.rayThrough(Eigen::Vector2d(u, v))));
  return z;
}

/// Gaussian noise of standard deviation sigma(z) on every valid pixel.
template <typename Sigma>
cv::Mat noisy(const cv::Mat& z, Sigma sigma, cv::RNG& rng) {
  cv::Mat out = z.clone();
  for (int v = 0; v < z.rows; ++v)
    for (int u = 0; u < z.cols; ++u) {
      float& p = out.at<float>(v, u);
      if (p > 0.0f) p += static_cast<float>(rng.gaussian(sigma(static_cast<double>(p))));
    }
  return out;
}

/// RMS of (a - b) over the pixels where `mask` is nonzero (and both are valid).
inline double rmsOver(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  double sum = 0.0;
  int n = 0;
  for (int v = 0; v < a.rows; ++v)
    for (int u = 0; u < a.cols; ++u) {
      if (!mask.at<std::uint8_t>(v, u)) continue;
      const float x = a.at<float>(v, u), y = b.at<float>(v, u);
      if (!(x > 0.0f) || !(y > 0.0f)) continue;
      sum += static_cast<double>(x - y) * static_cast<double>(x - y);
      ++n;
    }
  return n > 0 ? std::sqrt(sum / n) : 0.0;
}

}  // namespace air::test

#pragma once
// Input checks shared by the surface stage's parts (not part of its interface).
#include <opencv2/core.hpp>
#include <string>

namespace air::depth_detail {

/// Throws InvalidInput "<what>: ..." unless `image` is a non-empty single-channel float image
/// (and, when `expected` is not empty, of that size).
void requireDepthImage(const cv::Mat& image, const std::string& what, cv::Size expected = {});
/// Throws InvalidInput "<what>: ..." unless `mask` is a CV_8UC1 image of `size`.
void requireMask(const cv::Mat& mask, const std::string& what, cv::Size size);

/// Whether a depth sample is a measurement (positive and finite).
inline bool measured(float z) {
  return z > 0.0f && z < 1e30f;  // false for NaN, +inf and non-positive values
}

}  // namespace air::depth_detail

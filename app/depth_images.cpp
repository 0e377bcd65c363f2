#include "depth_images.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace air::app {

double validDepthFraction(const cv::Mat& depth) {
  if (depth.empty()) return 0.0;
  return static_cast<double>(cv::countNonZero(depth > 0.0f)) / static_cast<double>(depth.total());
}

cv::Vec2d previewRange(const cv::Mat& depth) {
  std::vector<float> valid;
  for (int r = 0; r < depth.rows; ++r) {
    const float* row = depth.ptr<float>(r);
    for (int c = 0; c < depth.cols; ++c)
      if (row[c] > 0.0f) valid.push_back(row[c]);
  }
  if (valid.empty()) return {0.5, 4.5};
  const auto at = [&](double q) {
    const auto k = static_cast<std::size_t>(q * static_cast<double>(valid.size() - 1));
    std::nth_element(valid.begin(), valid.begin() + static_cast<std::ptrdiff_t>(k), valid.end());
    return static_cast<double>(valid[k]);
  };
  const double lo = at(0.02);
  const double hi = at(0.98);
  return {lo, std::max(hi, lo + 0.01)};
}

cv::Mat depthPreview(const cv::Mat& depth, double near_m, double far_m) {
  CV_Assert(depth.type() == CV_32FC1 && far_m > near_m);
  cv::Mat scaled;
  depth.convertTo(scaled, CV_8UC1, 255.0 / (far_m - near_m), -255.0 * near_m / (far_m - near_m));
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar::all(0), depth <= 0.0f);
  return colour;
}

}  // namespace air::app

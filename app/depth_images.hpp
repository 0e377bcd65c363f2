#pragma once
// Depth images as people and summaries look at them.
#include <opencv2/core.hpp>

namespace air::app {

/// Fraction of pixels with a measurement (depth > 0) in a CV_32FC1 metres image; 0 when empty.
double validDepthFraction(const cv::Mat& depth);

/// False-colour view of a depth image (cv::COLORMAP_TURBO, near = blue, far = red) over
/// [near_m, far_m]; pixels without a measurement are black.
cv::Mat depthPreview(const cv::Mat& depth, double near_m, double far_m);

/// The range of valid depths (2nd to 98th percentile, so a few flying pixels do not flatten the
/// colours); {0.5, 4.5} when nothing is valid.
cv::Vec2d previewRange(const cv::Mat& depth);

}  // namespace air::app

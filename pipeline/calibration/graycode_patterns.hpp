#pragma once
// The images a projector shows for Gray-code calibration, and how a capture of them is laid out:
// OpenCV's structured_light Gray-code sequence (columns then rows, each bit followed by its
// inverse), then one all-white and one all-black frame for the shadow mask. The live and the
// virtual rig project exactly graycodePatterns(); the decoder reads captures in the same order.
#include <opencv2/core.hpp>
#include <vector>

namespace air {

/// Where each frame of a Gray-code capture sits, for a projector of the given size.
struct GrayCodeLayout {
  cv::Size projector;
  int column_bits = 0;     ///< ceil(log2(width))
  int row_bits = 0;        ///< ceil(log2(height))
  int pattern_images = 0;  ///< 2 * (column_bits + row_bits): a pattern and its inverse per bit
  int white_index = 0;     ///< = pattern_images
  int black_index = 0;     ///< = pattern_images + 1
  int total_images = 0;    ///< = pattern_images + 2

  /// Throws InvalidInput for a projector size that is not positive.
  static GrayCodeLayout of(cv::Size projector);
};

/// The projector images in cv::structured_light::GrayCodePattern::generate() order, then white,
/// then black: GrayCodeLayout::of(projector).total_images CV_8UC1 images of the projector's size.
std::vector<cv::Mat> graycodePatterns(cv::Size projector);

}  // namespace air

#include "calibration/graycode_patterns.hpp"

#include <opencv2/structured_light.hpp>
#include <string>

#include "geometry/errors.hpp"

namespace air {

namespace {

int bitsFor(int n) {
  int bits = 0;
  while ((1 << bits) < n) ++bits;
  return bits;
}

}  // namespace

GrayCodeLayout GrayCodeLayout::of(cv::Size projector) {
  if (projector.width < 2 || projector.height < 2)
    throw InvalidInput("Gray code: projector size " + std::to_string(projector.width) + "x" +
                       std::to_string(projector.height) + " must be at least 2x2 pixels");
  GrayCodeLayout l;
  l.projector = projector;
  l.column_bits = bitsFor(projector.width);
  l.row_bits = bitsFor(projector.height);
  l.pattern_images = 2 * (l.column_bits + l.row_bits);
  l.white_index = l.pattern_images;
  l.black_index = l.pattern_images + 1;
  l.total_images = l.pattern_images + 2;
  return l;
}

std::vector<cv::Mat> graycodePatterns(cv::Size projector) {
  const GrayCodeLayout layout = GrayCodeLayout::of(projector);
  const cv::Ptr<cv::structured_light::GrayCodePattern> code =
      cv::structured_light::GrayCodePattern::create(projector.width, projector.height);
  std::vector<cv::Mat> images;
  code->generate(images);
  cv::Mat black;
  cv::Mat white;
  code->getImagesForShadowMasks(black, white);
  images.push_back(white);
  images.push_back(black);
  // OpenCV's own count and ours must agree: the capture loader checks folders against ours.
  CV_Assert(static_cast<int>(images.size()) == layout.total_images);
  return images;
}

}  // namespace air

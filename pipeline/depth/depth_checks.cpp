#include "depth/depth_checks.hpp"

#include "geometry/errors.hpp"

namespace air::depth_detail {

namespace {

std::string sizeText(cv::Size s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

}  // namespace

void requireDepthImage(const cv::Mat& image, const std::string& what, cv::Size expected) {
  if (image.empty()) throw InvalidInput(what + ": the depth image is empty");
  if (image.type() != CV_32FC1)
    throw InvalidInput(what + ": the depth image must be CV_32FC1 (float metres), not type " +
                       std::to_string(image.type()) + " with " + std::to_string(image.channels()) +
                       " channel(s)");
  if (expected.area() > 0 && image.size() != expected)
    throw InvalidInput(what + ": the depth image is " + sizeText(image.size()) +
                       ", the depth camera's size is " + sizeText(expected));
}

void requireMask(const cv::Mat& mask, const std::string& what, cv::Size size) {
  if (mask.type() != CV_8UC1 || mask.size() != size)
    throw InvalidInput(what + ": the mask must be CV_8UC1 of " + sizeText(size));
}

}  // namespace air::depth_detail

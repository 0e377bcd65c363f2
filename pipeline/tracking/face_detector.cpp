#include "tracking/face_detector.hpp"

#include <algorithm>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "geometry/errors.hpp"

namespace air::tracking {

struct FaceDetector::Impl {
  // detectMultiScale is not const; the classifier holds scratch state.
  mutable cv::CascadeClassifier cascade;
  mutable cv::Mat grey;
};

FaceDetector::FaceDetector(const std::string& cascade_file)
    : file_(cascade_file), impl_(std::make_unique<Impl>()) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(cascade_file, ec))
    throw FileError(cascade_file, "",
                    "face cascade not found (Debian installs it with the package opencv-data)");
  bool loaded = false;
  try {
    loaded = impl_->cascade.load(cascade_file);
  } catch (const cv::Exception& e) {
    throw FileError(cascade_file, "", std::string("not an OpenCV cascade: ") + e.what());
  }
  if (!loaded || impl_->cascade.empty())
    throw FileError(cascade_file, "", "not an OpenCV cascade classifier file");
}

FaceDetector::~FaceDetector() = default;
FaceDetector::FaceDetector(FaceDetector&&) noexcept = default;
FaceDetector& FaceDetector::operator=(FaceDetector&&) noexcept = default;

std::vector<cv::Rect> FaceDetector::detect(const cv::Mat& image, const cv::Rect& roi, int min_size,
                                           int max_size, double scale_factor,
                                           int min_neighbors) const {
  if (image.empty()) return {};
  if (image.type() != CV_8UC3 && image.type() != CV_8UC1)
    throw InvalidInput("face detection: the image must be 8-bit BGR or grey (got type " +
                       std::to_string(image.type()) + ")");
  const cv::Rect clipped = roi & cv::Rect(0, 0, image.cols, image.rows);
  if (clipped.width < min_size || clipped.height < min_size) return {};
  const cv::Mat patch = image(clipped);
  if (patch.channels() == 3) {
    cv::cvtColor(patch, impl_->grey, cv::COLOR_BGR2GRAY);
  } else {
    patch.copyTo(impl_->grey);
  }
  cv::equalizeHist(impl_->grey, impl_->grey);
  std::vector<cv::Rect> faces;
  impl_->cascade.detectMultiScale(impl_->grey, faces, scale_factor, min_neighbors, 0,
                                  cv::Size(min_size, min_size),
                                  max_size > 0 ? cv::Size(max_size, max_size) : cv::Size());
  for (cv::Rect& f : faces) f += clipped.tl();
  std::sort(faces.begin(), faces.end(),
            [](const cv::Rect& a, const cv::Rect& b) { return a.area() > b.area(); });
  return faces;
}

}  // namespace air::tracking

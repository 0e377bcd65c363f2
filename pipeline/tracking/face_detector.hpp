#pragma once
// Frontal faces in a colour image with OpenCV's Haar cascades, the ones Debian's opencv-data
// installs. The head tracker uses it, when enabled, to refine a head's position sideways: the
// depth fit locates the head well along the ray, a face in the colour image locates it well
// across the ray. cv::CascadeClassifier stays out of this header (opencv_objdetect is private).
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace air::tracking {

/// Where Debian's opencv-data puts the default frontal-face cascade.
inline constexpr const char* kDefaultFaceCascade =
    "/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml";

class FaceDetector {
 public:
  /// Loads the cascade. Throws air::FileError naming the file when it is missing or is not a
  /// cascade (install opencv-data, or set the path).
  explicit FaceDetector(const std::string& cascade_file = kDefaultFaceCascade);
  ~FaceDetector();
  FaceDetector(FaceDetector&&) noexcept;
  FaceDetector& operator=(FaceDetector&&) noexcept;

  const std::string& file() const { return file_; }

  /// Faces (image pixels) inside `roi` of `image` (BGR CV_8UC3 or grey CV_8UC1), between min_size
  /// and max_size pixels wide (0 = no upper bound), largest first. An empty or out-of-image roi
  /// gives no faces; `roi` is clipped to the image.
  std::vector<cv::Rect> detect(const cv::Mat& image, const cv::Rect& roi, int min_size = 24,
                               int max_size = 0, double scale_factor = 1.1,
                               int min_neighbors = 4) const;

 private:
  struct Impl;
  std::string file_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace air::tracking

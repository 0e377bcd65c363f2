#pragma once
// A Gray-code capture on disk: DIR holds one sub-folder per board pose; each holds the camera
// images of that pose's sequence, named by projection index (000.png, 001.png, ...) in the order
// of graycodePatterns(). Scanning checks the layout before anything is decoded, so a missing or
// extra image is reported by folder and file name rather than as a failed calibration.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace air {

/// The camera images of one board pose, in projection order (8-bit grey).
struct GrayCodePose {
  std::string name;             ///< the pose folder's name, or a label; used in reports
  std::vector<cv::Mat> images;  ///< GrayCodeLayout::total_images CV_8UC1 images, one size
};

struct GrayCodeCaptureFolder {
  struct Pose {
    std::string name;                ///< sub-folder name
    std::string folder;              ///< its path
    std::vector<std::string> files;  ///< image paths, index i = projection index i
  };
  std::string dir;
  cv::Size projector;
  std::vector<Pose> poses;  ///< sorted by folder name
};

/// Validates the layout of `dir` for a projector of the given size: every sub-folder must hold
/// exactly GrayCodeLayout::total_images images numbered 0..N-1 (.png .jpg .jpeg .bmp .tif .tiff
/// .pgm .ppm). Throws FileError naming the folder and the file (missing, extra, duplicated or
/// misnamed), or naming `dir` when it is not a folder or holds no pose folders.
GrayCodeCaptureFolder scanGrayCodeCapture(const std::string& dir, cv::Size projector);

/// Reads one pose's images as 8-bit grey. Throws FileError naming the file that cannot be read
/// or whose size differs from the first image of the sequence.
GrayCodePose loadGrayCodePose(const GrayCodeCaptureFolder::Pose& pose);

}  // namespace air

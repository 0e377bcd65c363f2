#pragma once
// A Gray-code capture on disk: DIR holds one sub-folder per board pose; each holds the camera
// images of that pose's sequence in the order of graycodePatterns(), numbered: any name that
// ends in the image's number is read (000.png, 00.png, graycode_00.png as the common Python
// procam tools write, img_0001.jpg counting from 1), sorted by that number, one naming per pose
// folder. Pose folders are taken in natural order (pose_2 before pose_10). Scanning checks the
// layout before anything is decoded, so a missing, extra or misnamed image is reported by folder
// and file name rather than as a failed calibration; describeGrayCodeCapture says what it
// understood.
#include <functional>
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
  /// How a pose folder's images are named: prefix, the number (zero-padded to `digits`), ext.
  struct Naming {
    std::string prefix;      ///< "graycode_", "img_" or ""
    std::size_t digits = 3;  ///< the first image's digits (padding)
    std::string ext = ".png";
    long first = 0;  ///< the first projection's number: 0 or 1
  };
  struct Pose {
    std::string name;                ///< sub-folder name
    std::string folder;              ///< its path
    std::vector<std::string> files;  ///< image paths, index i = projection index i
    Naming naming;
  };
  std::string dir;
  cv::Size projector;
  std::vector<Pose> poses;  ///< in natural order of the folders' names
};

/// Validates the layout of `dir` for a projector of the given size: every sub-folder must hold
/// exactly GrayCodeLayout::total_images images (.png .jpg .jpeg .bmp .tif .tiff .pgm .ppm)
/// numbered from 0 or 1 without a gap, their names one prefix and one extension. Throws FileError
/// naming the folder and the file (missing, extra, duplicated, unnumbered, another naming, a
/// sequence that starts past 1), or naming `dir` when it is not a folder or holds no pose folders.
GrayCodeCaptureFolder scanGrayCodeCapture(const std::string& dir, cv::Size projector);

/// The layout understood, one line: "5 pose folders (pose_0 ... pose_4), 42 images each named
/// graycode_00.png ... graycode_41.png, in number order"; poses named otherwise are listed.
std::string describeGrayCodeCapture(const GrayCodeCaptureFolder& capture);

/// Reads an image file as 8-bit grey (cv::imread, which is safe to call from several threads).
/// Refuses files over 256 MiB before reading them. Throws FileError naming the file.
cv::Mat readGreyImage(const std::string& file);

/// Reads the capture's images on `threads` threads (0: one per core) and hands each to `use` on
/// the calling thread, pose by pose: its white and black images first (GrayCodeLayout's
/// white_index, black_index), then its patterns in capture order. The readers stay at most `ahead`
/// images ahead of `use`; `use` returning false skips the rest of that pose (not read). An image is
/// freed when `use` returns, unless `use` kept a reference to it. Errors
/// (FileError naming the file: unreadable, or not the size of the pose's first image) surface in
/// that order; whatever `use` throws stops the reading.
void forEachGrayCodeImage(
    const GrayCodeCaptureFolder& capture, unsigned threads, int ahead,
    const std::function<bool(std::size_t pose, int index, const cv::Mat& image)>& use);

/// The same a whole pose at a time, its images in capture order (a pose and a few images ahead).
void forEachGrayCodePose(const GrayCodeCaptureFolder& capture, unsigned threads,
                         const std::function<void(GrayCodePose&&)>& use);

/// Reads one pose's images as 8-bit grey. Throws FileError naming the file that cannot be read
/// or whose size differs from the first image of the sequence.
GrayCodePose loadGrayCodePose(const GrayCodeCaptureFolder::Pose& pose);

}  // namespace air

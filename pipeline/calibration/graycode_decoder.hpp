#pragma once
// Gray-code decoding near the board corners and the corners' sub-pixel projector coordinates
// (Moreno & Taubin, "Simple, accurate, and robust projector-camera calibration", 3DIMPVT 2012):
// decode the camera pixels in a window around each chessboard corner with OpenCV's
// structured_light GrayCodePattern, fit a local homography from those camera pixels to their
// projector pixels, and map the corner through it. Only the windows are decoded: the method needs
// nothing else, and it keeps a 1280x1024 pose to a few milliseconds.
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calibration/chessboard.hpp"
#include "calibration/graycode_capture.hpp"
#include "calibration/graycode_patterns.hpp"

namespace cv::structured_light {
class GrayCodePattern;
}

namespace air {

struct GrayCodeDecodeOptions {
  /// Minimum |pattern - inverse| (grey levels) for a bit to count; a pixel with any bit below it
  /// is not decoded (OpenCV's whiteThreshold). Low, because the pattern/inverse pair already
  /// cancels albedo and ambient light; it only rejects pixels on a stripe edge.
  int white_threshold = 4;
  /// Minimum white - black (grey levels) for a pixel to count as lit by the projector (the
  /// shadow mask; OpenCV's blackThreshold). Also the least median contrast on the board for a
  /// pose to be decoded at all.
  int black_threshold = 15;
  /// Half side of the window around each corner, camera pixels (window = 2r+1 square).
  int window_radius = 20;
  /// Decode every step-th pixel of each window, in x and y: 441 pixels of a 41x41 window still
  /// average the half-pixel quantisation of decoded coordinates to a few hundredths of a pixel,
  /// at a quarter of the decoding and fitting time.
  int window_step = 2;
  /// A corner whose window has fewer decoded pixels (or homography inliers) is rejected.
  int min_decoded_pixels = 60;
  /// RANSAC inlier threshold of the local homography, projector pixels: above the half-pixel
  /// quantisation of decoded coordinates, below a wrongly decoded bit.
  double ransac_threshold_px = 2.0;
  /// The board is searched at 1/4 and 1/2 resolution, then found precisely in its region at full
  /// resolution. Also search the whole full-resolution image when those fail (for boards with
  /// squares under ~10 pixels; slow: seconds per image that holds no board).
  bool full_resolution_search = false;

  /// Empty when valid; otherwise a reason naming the field.
  std::string invalidReason() const;
};

/// One pose's board corners in camera and projector, with why the others were not used.
struct GrayCodePoseCorners {
  std::string name;
  BoardDetection board;                ///< in the all-white image
  std::vector<int> ids;                ///< board corner ids (BoardSpec::objectPoints) mapped
  std::vector<cv::Point2f> camera;     ///< parallel to ids: camera pixel of the corner
  std::vector<cv::Point2f> projector;  ///< parallel to ids: sub-pixel projector pixel
  std::vector<int> decoded_pixels;     ///< parallel to ids: decoded pixels in its window
  int corners_rejected = 0;
  std::string rejection;          ///< why corners were rejected, with counts
  double decoded_fraction = 0.0;  ///< decoded / all pixels of the corner windows
  double contrast = 0.0;          ///< median white - black over the board, grey levels
  std::string reason;             ///< why the pose is unusable; empty when usable
  bool usable() const { return reason.empty(); }
};

/// What a pose's white and black images give before any pattern is read: the board, the
/// projector's contrast on it and the corner windows to decode (`corners.reason` set when the
/// pose cannot be decoded).
struct GrayCodeWindows {
  GrayCodePoseCorners corners;  ///< name, board, contrast; the corners themselves come later
  cv::Mat mask;                 ///< CV_8UC1, the window pixels to decode
  cv::Mat white, black;         ///< the two images (the shadow mask)
};

/// A camera point mapped into the projector through the local homography of its window.
struct GrayCodeLocalMap {
  enum class Failure { None, TooFewDecoded, NoHomography, OutsideProjector };
  Failure failure = Failure::None;
  cv::Point2f projector;   ///< valid when failure == None
  int decoded_pixels = 0;  ///< decoded pixels in the window
  int inliers = 0;         ///< of those, consistent with the homography
};

class GrayCodeDecoder {
 public:
  /// Throws InvalidInput for an invalid projector size or options.
  explicit GrayCodeDecoder(cv::Size projector, GrayCodeDecodeOptions options = {});

  const GrayCodeLayout& layout() const { return layout_; }
  const GrayCodeDecodeOptions& options() const { return options_; }

  /// Decodes the camera pixels where `mask` (CV_8UC1, same size) is non-zero; an empty mask
  /// decodes every pixel. Returns CV_32SC2 projector pixels (column, row), (-1, -1) where a pixel
  /// is in shadow or a bit is ambiguous. `images` in capture order, CV_8UC1.
  cv::Mat decodePixels(const std::vector<cv::Mat>& images, const cv::Mat& mask = {}) const;

  /// Maps a camera point into the projector (Moreno & Taubin): a homography fitted (RANSAC) to
  /// the decoded pixels of `decoded` (from decodePixels) in the window around the point.
  GrayCodeLocalMap mapToProjector(const cv::Mat& decoded, cv::Point2f camera) const;

  /// Finds the board in the pose's white image and maps its corners into the projector. A pose
  /// whose board is not found or whose patterns are not decoded comes back with `reason` set.
  /// Throws InvalidInput when the pose holds the wrong number of images or images of mixed size.
  GrayCodePoseCorners projectorCorners(const GrayCodePose& pose, const BoardSpec& board) const;

  /// projectorCorners in its stages, for images that arrive one by one (GrayCodeBits): the
  /// board and windows from the white and black images (CV_8UC1, one size), then the corners from
  /// the decoded windows.
  GrayCodeWindows windows(const std::string& name, const cv::Mat& white, const cv::Mat& black,
                          const BoardSpec& board) const;
  GrayCodePoseCorners cornersFromDecoded(GrayCodeWindows windows, const cv::Mat& decoded) const;

 private:
  GrayCodeLayout layout_;
  GrayCodeDecodeOptions options_;
  cv::Ptr<cv::structured_light::GrayCodePattern> code_;  // its header stays in the source
};

/// The windows' pixels decoded as the pattern images arrive, each image dropped once its bits are
/// taken (a pattern waits only for its inverse): what decodePixels gives from all images at once,
/// bit for bit (OpenCV's getProjPixel: the shadow mask, whiteThreshold, Gray to binary, range).
class GrayCodeBits {
 public:
  GrayCodeBits(const GrayCodeDecoder& decoder, const GrayCodeWindows& windows);
  /// Pattern image `index` (capture order, 0 .. pattern_images - 1, CV_8UC1, the windows' size);
  /// an inverse (odd index) must follow its pattern.
  void add(int index, const cv::Mat& image);
  /// Once every pattern image was added: CV_32SC2 as GrayCodeDecoder::decodePixels.
  cv::Mat decoded() const;

 private:
  GrayCodeLayout layout_;
  int white_threshold_;
  cv::Size size_;
  std::vector<int> pixels_;          // linear indices of the lit window pixels
  std::vector<std::uint64_t> gray_;  // per pixel: Gray-code bits, columns' then rows'
  std::vector<unsigned char> ambiguous_;
  std::vector<unsigned char> pending_;  // the last pattern's values, until its inverse
  int pending_pair_ = -1;
  std::vector<unsigned char> have_;
};

}  // namespace air

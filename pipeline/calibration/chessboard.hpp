#pragma once
// Calibration boards and their detection in camera images: chessboards (inner corners, as OpenCV
// counts them) and ChArUco boards, with the quality figures a capture check needs.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "geometry/pinhole_camera.hpp"

namespace air {

struct BoardSpec {
  enum class Kind { Chessboard, Charuco };
  Kind kind = Kind::Chessboard;
  int cols = 9;          ///< inner corners along x (Charuco: squares along x)
  int rows = 6;          ///< inner corners along y (Charuco: squares along y)
  double square = 0.04;  ///< metres (or the caller's unit)
  double marker = 0.03;  ///< Charuco marker side, same unit
  int dictionary = 0;    ///< Charuco: cv::aruco predefined dictionary id (0 = DICT_4X4_50)

  /// Board points in the board frame (z = 0), in detection order; ids index into it for Charuco
  /// (whose points are OpenCV's CharucoBoard::chessboardCorners: the inner corners, row by row).
  std::vector<cv::Point3f> objectPoints() const;
  int cornerCount() const;
  /// Empty when valid; otherwise a reason naming the field (for Charuco: the marker fits inside
  /// a square, the dictionary holds enough markers).
  std::string invalidReason() const;
  /// Parses "9x6" into cols and rows; false when malformed.
  static bool parseSize(const std::string& text, int* cols, int* rows);
  /// Parses an OpenCV predefined dictionary name ("DICT_4X4_50", or "4X4_50", "APRILTAG_36h11",
  /// "ARUCO_ORIGINAL"; any case) into its id; false when unknown.
  static bool parseDictionary(const std::string& text, int* dictionary);
  /// The names parseDictionary accepts, for messages.
  static std::string dictionaryNames();
};

/// The printable image of a ChArUco board (OpenCV's CharucoBoard::draw), `pixels_per_square`
/// per square, with a white border of `margin_px`. 8-bit grey.
cv::Mat drawCharucoBoard(const BoardSpec& spec, int pixels_per_square, int margin_px);

struct BoardDetection {
  bool found = false;
  std::string reason;                ///< why not found, for the user
  std::vector<cv::Point2f> corners;  ///< subpixel image points
  std::vector<int> ids;  ///< indices into BoardSpec::objectPoints() (all for chessboards)
  /// Variance of the Laplacian over the board region, scaled to a contrast of 200 grey levels
  /// (a faint board, projected on a far wall or in dim light, is not a blurred one).
  double sharpness = 0.0;
  double coverage = 0.0;  ///< board's bounding-box area over the image area
};

/// Finds the board in an 8-bit image (grey or BGR). Chessboards use OpenCV's sector-based
/// detector (findChessboardCornersSB, subpixel by itself), falling back to findChessboardCorners +
/// cornerSubPix. Corners come in a canonical order for boards with one odd and one even count:
/// starting next to the black outer square (see chessboard.cpp).
BoardDetection detectBoard(const cv::Mat& image, const BoardSpec& spec);

/// The board's pose in the camera (camera_from_board) from its corners (solvePnP, iterative);
/// nullopt when OpenCV finds none.
std::optional<Eigen::Isometry3d> cameraFromBoard(const std::vector<cv::Point3f>& object_points,
                                                 const std::vector<cv::Point2f>& image_points,
                                                 const PinholeCamera& camera);

}  // namespace air

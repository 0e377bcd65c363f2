#pragma once
// The paper's evaluation metric (§4): the mean dislocation of checkerboard corners between a
// base and a test view, (1/N) sum |P_base - P_i|, measured on images of the projected
// checkerboard seen from the user's eye. Corners are found in the test image with OpenCV:
// the whole board at once where its detector succeeds, otherwise corner by corner near where the
// base says each should be, so a board broken by an obstacle still yields the corners that are
// there. A corner that cannot be found is counted as missing, never as a small error.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace air {

struct CornerSearchOptions {
  int inner_cols = 9;  ///< the checkerboard's inner corners along its width
  int inner_rows = 6;  ///< and along its height
  /// How far from its base position a corner is looked for, pixels (corner by corner). Larger
  /// finds grossly displaced corners; it must stay under half a square or neighbours are taken.
  double search_radius_px = 12.0;
  /// Minimum contrast (grey levels) between the dark and light quadrants of a corner: below it
  /// the spot is not a checkerboard corner (a hole, a shadow, the wrong content).
  double min_contrast = 30.0;
  /// Whole-board detection first (OpenCV's findChessboardCornersSB); off: corner by corner only.
  bool try_whole_board = true;

  std::string invalidReason() const;
};

struct CornerMeasurement {
  std::vector<cv::Point2f> points;  ///< per base corner; meaningful where found[i]
  std::vector<bool> found;
  bool whole_board = false;  ///< the board detector found every corner at once
  int foundCount() const;
};

/// Finds the checkerboard's corners in `image` (8-bit grey or BGR), one per `base` corner
/// (row-major, as CheckerContent lists them). Throws InvalidInput for an empty image, a size
/// mismatch between base and the board, or invalid options.
CornerMeasurement measureCorners(const cv::Mat& image, const std::vector<cv::Point2f>& base,
                                 const CornerSearchOptions& options = {});

struct Dislocation {
  double mean_px = 0.0;  ///< over the corners found; 0 when none
  double max_px = 0.0;
  int corners_found = 0;
  int corners_total = 0;
  /// Fewer than `min_found_fraction` of the corners were found: the scene failed.
  bool failed = true;
};

/// The paper's figure for one view. `min_found_fraction` (default 0.9, the rule) decides
/// `failed`.
Dislocation cornerDislocation(const std::vector<cv::Point2f>& base,
                              const CornerMeasurement& measured, double min_found_fraction = 0.9);

}  // namespace air

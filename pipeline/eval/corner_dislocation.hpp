#pragma once
// The paper's evaluation metric (§4): the mean dislocation of checkerboard corners between a
// base and a test view, (1/N) sum |P_base - P_i|, measured on images of the projected
// checkerboard seen from the user's eye. Corners are found in the test image with OpenCV: the
// whole board at once where its detector succeeds (it searches the base's box and four squares
// around it) and the grid it finds is not part of a larger checker pattern, otherwise corner by
// corner, each the strong X-junction nearest where the base says it should be, searched over a
// window about it (the search does not start at the answer), so a board
// broken by an obstacle still yields the corners that are there. The figure counts only the
// corners the projector can light where the eye sees them: a lit corner that cannot be found is a
// miss that counts (coverage), never a small error; corners in the projector's shadow are reported
// apart.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace air {

struct CornerSearchOptions {
  int inner_cols = 9;  ///< the checkerboard's inner corners along its width
  int inner_rows = 6;  ///< and along its height
  /// Corner by corner, each corner is the X-junction nearest its base position among those
  /// within 60% of the strongest in a square window about it, of half-width window_squares
  /// times the board's square there. 0.4: the
  /// window holds no other corner while a corner is less than 0.6 squares off; on the
  /// evaluation's views (squares of about 44 px at 1920 x 1080) it is 35 px wide (17.6 px each
  /// way), five times the worst dislocation a filled correction shows there (about 1.5 px max on
  /// the true rig, 7 px on a poorly calibrated one), and at the shift test's 70 px squares it
  /// reaches 28 px each way (the 20 px shift is found).
  double window_squares = 0.4;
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
  /// Over the lit corners found (0 when none): mean, 95th percentile (nearest rank) and max.
  double mean_px = 0.0;
  double p95_px = 0.0;
  double max_px = 0.0;
  int corners_total = 0;  ///< the board's inner corners
  /// Those the projector can light where the eye sees them (every corner when not known).
  int corners_lit = 0;
  int corners_found = 0;  ///< lit corners found
  double coverage = 0.0;  ///< corners_found / corners_lit (0 when none is lit)
  /// The corners in the projector's shadow as the eye sees it, apart from the figure: how many,
  /// and how many of them the detector found anyway (not counted in the figure).
  int corners_shadow = 0;
  int shadow_found = 0;
  /// The coverage is under the minimum (or no corner is lit): the scene failed, and its mean is
  /// not a result.
  bool failed = true;
  double shadowFraction() const;  ///< corners_shadow / corners_total
};

/// The paper's figure for one view. `lit` (per base corner; empty: all lit) says which corners
/// the projector can light where the eye sees them; `min_coverage` (default 0.95, the
/// evaluation issue's rule) decides `failed`. Throws InvalidInput when the sizes disagree.
Dislocation cornerDislocation(const std::vector<cv::Point2f>& base,
                              const CornerMeasurement& measured, const std::vector<bool>& lit = {},
                              double min_coverage = 0.95);

}  // namespace air

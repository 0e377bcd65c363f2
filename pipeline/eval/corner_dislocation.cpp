#include "eval/corner_dislocation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "geometry/errors.hpp"

namespace air {

namespace {

/// How far off its base (in squares) a whole board is still looked for and taken.
constexpr double kWholeBoardReach = 4.0;

cv::Mat toGrey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return grey;
}

double meanDistance(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += cv::norm(a[i] - b[i]);
  return a.empty() ? 0.0 : sum / static_cast<double>(a.size());
}

/// Bilinear grey value at p (the image border clamps).
float greyAt(const cv::Mat& grey, cv::Point2f p) {
  cv::Mat patch;
  cv::getRectSubPix(grey, cv::Size(1, 1), p, patch, CV_32F);
  return patch.at<float>(0, 0);
}

/// Contrast of a checkerboard X-junction at p: the two diagonal quadrant pairs differ, each pair
/// agrees. `arm` is the sampling distance along the diagonals (pixels).
double saddleContrast(const cv::Mat& grey, cv::Point2f p, float arm) {
  const auto a = static_cast<double>(greyAt(grey, p + cv::Point2f(-arm, -arm)));
  const auto b = static_cast<double>(greyAt(grey, p + cv::Point2f(arm, -arm)));
  const auto c = static_cast<double>(greyAt(grey, p + cv::Point2f(arm, arm)));
  const auto d = static_cast<double>(greyAt(grey, p + cv::Point2f(-arm, arm)));
  const double between = std::abs(0.5 * (a + c) - 0.5 * (b + d));
  const double within = std::max(std::abs(a - c), std::abs(b - d));
  return between - within;
}

// Whether the detector's grid continues past one of its sides: X-junctions where the grid,
// extrapolated by one step, should meet the board's outer edge (a square against the margin,
// no X). Then the detection is a part of some larger checker pattern (an obstacle's edge or a
// lit band adding a row of false junctions next to a row the detector left out) and which part
// is the board is ambiguous by a whole square: it is not taken as the board.
bool partOfALargerPattern(const cv::Mat& grey, const std::vector<cv::Point2f>& grid,
                          const CornerSearchOptions& options, double square) {
  const int cols = options.inner_cols, rows = options.inner_rows;
  const auto at = [&](int r, int c) {
    return grid[static_cast<std::size_t>(r) * static_cast<std::size_t>(cols) +
                static_cast<std::size_t>(c)];
  };
  const float arm = static_cast<float>(std::max(1.5, 0.2 * square));
  const cv::Rect2f inside(arm + 1.0f, arm + 1.0f, static_cast<float>(grey.cols) - 2 * arm - 2.0f,
                          static_cast<float>(grey.rows) - 2 * arm - 2.0f);
  // One side: the line of `n` corners at (r0 + k dr_along, c0 + k dc_along), extrapolated one
  // step away from its inner neighbour line (at offset dr_in, dc_in).
  const auto sideContinues = [&](int r0, int c0, int dr_along, int dc_along, int dr_in, int dc_in,
                                 int n) {
    int junctions = 0, inside_count = 0;
    for (int k = 0; k < n; ++k) {
      const int r = r0 + k * dr_along, c = c0 + k * dc_along;
      const cv::Point2f p = 2.0f * at(r, c) - at(r + dr_in, c + dc_in);
      if (!inside.contains(p)) continue;
      ++inside_count;
      if (saddleContrast(grey, p, arm) >= options.min_contrast) ++junctions;
    }
    return inside_count > 0 && 2 * junctions > n;
  };
  return sideContinues(0, 0, 0, 1, 1, 0, cols) ||          // above the first row
         sideContinues(rows - 1, 0, 0, 1, -1, 0, cols) ||  // below the last row
         sideContinues(0, 0, 1, 0, 0, 1, rows) ||          // left of the first column
         sideContinues(0, cols - 1, 1, 0, 0, -1, rows);    // right of the last column
}

}  // namespace

std::string CornerSearchOptions::invalidReason() const {
  if (inner_cols < 2 || inner_rows < 2) return "inner_cols/inner_rows: need at least 2 x 2";
  if (!(window_squares >= 0.05 && window_squares <= 0.5))
    return "window_squares: must be in [0.05, 0.5] squares (a wider window takes neighbours)";
  if (!(min_contrast > 0.0)) return "min_contrast: must be positive";
  return "";
}

int CornerMeasurement::foundCount() const {
  return static_cast<int>(std::count(found.begin(), found.end(), true));
}

CornerMeasurement measureCorners(const cv::Mat& image, const std::vector<cv::Point2f>& base,
                                 const CornerSearchOptions& options) {
  if (const std::string why = options.invalidReason(); !why.empty())
    throw InvalidInput("corner search options." + why);
  if (image.empty() || image.depth() != CV_8U)
    throw InvalidInput("corner search: the image is empty or not 8-bit");
  const auto total =
      static_cast<std::size_t>(options.inner_cols) * static_cast<std::size_t>(options.inner_rows);
  if (base.size() != total)
    throw InvalidInput("corner search: " + std::to_string(base.size()) + " base corners for a " +
                       std::to_string(options.inner_cols) + "x" +
                       std::to_string(options.inner_rows) + " board");
  const cv::Mat grey = toGrey(image);
  CornerMeasurement m;
  m.points.assign(total, cv::Point2f(0, 0));
  m.found.assign(total, false);

  // A typical square side in pixels, from the base layout: sets the windows below.
  double square = 0.0;
  for (int r = 0; r < options.inner_rows; ++r)
    for (int c = 0; c + 1 < options.inner_cols; ++c) {
      const std::size_t i =
          static_cast<std::size_t>(r) * static_cast<std::size_t>(options.inner_cols) +
          static_cast<std::size_t>(c);
      square += cv::norm(base[i + 1] - base[i]);
    }
  square /= static_cast<double>(options.inner_rows * (options.inner_cols - 1));

  const double window = options.window_squares * square;  // corner by corner, pixels
  if (options.try_whole_board) {
    // Only where the board can be: the base corners' box plus the outer squares and as much
    // again, for an uncorrected board that lies well off its base (the detector's cost grows
    // with the area it searches).
    const cv::Rect box = cv::boundingRect(base);
    const int pad = static_cast<int>(std::ceil(kWholeBoardReach * square + window));
    const cv::Rect roi =
        cv::Rect(box.x - pad, box.y - pad, box.width + 2 * pad, box.height + 2 * pad) &
        cv::Rect(0, 0, grey.cols, grey.rows);
    std::vector<cv::Point2f> corners;
    const bool ok = !roi.empty() && cv::findChessboardCornersSB(
                                        grey(roi), cv::Size(options.inner_cols, options.inner_rows),
                                        corners, cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
    for (cv::Point2f& p : corners)
      p += cv::Point2f(static_cast<float>(roi.x), static_cast<float>(roi.y));
    if (ok && corners.size() == total) {
      // The detector's order may run from either end: take the one that matches the base.
      std::vector<cv::Point2f> reversed(corners.rbegin(), corners.rend());
      const std::vector<cv::Point2f>& best =
          meanDistance(corners, base) <= meanDistance(reversed, base) ? corners : reversed;
      // A whole board found is the board, wherever it lies (its grid leaves no doubt which
      // corner is which, only from which end it is listed): its dislocation is measured even
      // when large, as for an uncorrected projection. Only a board further off than the
      // search reach is taken as some other pattern.
      if (meanDistance(best, base) <= kWholeBoardReach * square + window &&
          !partOfALargerPattern(grey, corners, options, square)) {
        m.points = best;
        m.found.assign(total, true);
        m.whole_board = true;
        return m;
      }
    }
  }

  // Corner by corner: a strong X-junction in the window about the base position (the candidate
  // nearest it, below), refined to subpixel from there and accepted when it stays in the window
  // on a real X-junction. The search does not start at the answer: a corner 20 px off is found
  // 20 px off. The junction's strength at each pixel is its saddle contrast with a whole-pixel
  // arm, which is flat within an arm of the junction: a candidate's start is the centroid of its
  // pixels near its peak (a square centred on the junction), then cornerSubPix.
  // The detector reads within 0.2 squares of the corner (its saddle arms 0.15 squares along
  // each axis, cornerSubPix's window 0.2 squares each way): inside the 0.25 squares the
  // evaluation checks are lit (reachableCorners), with a margin for the subpixel refinement's
  // drift, so a shadow just beyond the checked square does not spoil a lit corner.
  const int reach = std::max(1, static_cast<int>(std::floor(window)));
  const int arm_px = std::max(1, static_cast<int>(std::lround(0.15 * square)));
  const float arm = static_cast<float>(std::max(1.5, 0.15 * square));
  const int half = std::max(2, static_cast<int>(std::lround(std::min(12.0, 0.2 * square))));
  const int margin = std::max(arm_px, half) + 1;
  const cv::Rect inside(margin, margin, grey.cols - 2 * margin, grey.rows - 2 * margin);
  const auto contrastAt = [&](int x, int y) {
    const auto at = [&](int dx, int dy) {
      return static_cast<double>(grey.at<unsigned char>(y + dy, x + dx));
    };
    const double a = at(-arm_px, -arm_px), b = at(arm_px, -arm_px);
    const double c = at(arm_px, arm_px), d = at(-arm_px, arm_px);
    return std::abs(0.5 * (a + c) - 0.5 * (b + d)) - std::max(std::abs(a - c), std::abs(b - d));
  };
  cv::Mat_<double> strength;
  for (std::size_t i = 0; i < total; ++i) {
    const int cx = cvRound(base[i].x), cy = cvRound(base[i].y);
    const cv::Rect win = cv::Rect(cx - reach, cy - reach, 2 * reach + 1, 2 * reach + 1) & inside;
    if (win.empty()) continue;
    strength.create(win.height, win.width);
    double best = -1e9;
    for (int y = 0; y < win.height; ++y)
      for (int x = 0; x < win.width; ++x) {
        const double c = contrastAt(win.x + x, win.y + y);
        strength(y, x) = c;
        best = std::max(best, c);
      }
    if (best < options.min_contrast) continue;
    // The candidates: each connected region where the junction strength is within 60% of the
    // window's strongest (a real junction and, beside an obstacle's ragged edge, false ones);
    // each one's start is the centroid of its pixels within 80% of its own peak. The nearest to
    // where the corner belongs is taken: the strongest alone can be a false junction at the
    // window's edge while the real one, as strong, sits at its centre.
    cv::Mat mask(win.size(), CV_8UC1, cv::Scalar(0));
    const double level = std::max(options.min_contrast, 0.6 * best);
    for (int y = 0; y < win.height; ++y)
      for (int x = 0; x < win.width; ++x)
        if (strength(y, x) >= level) mask.at<unsigned char>(y, x) = 1;
    cv::Mat labels;
    const int regions = cv::connectedComponents(mask, labels, 8, CV_32S);
    std::vector<double> peak(static_cast<std::size_t>(regions), 0.0);
    for (int y = 0; y < win.height; ++y)
      for (int x = 0; x < win.width; ++x) {
        const int l = labels.at<int>(y, x);
        if (l > 0)
          peak[static_cast<std::size_t>(l)] =
              std::max(peak[static_cast<std::size_t>(l)], strength(y, x));
      }
    std::vector<cv::Point2d> sum(static_cast<std::size_t>(regions), cv::Point2d(0, 0));
    std::vector<int> count(static_cast<std::size_t>(regions), 0);
    for (int y = 0; y < win.height; ++y)
      for (int x = 0; x < win.width; ++x) {
        const int l = labels.at<int>(y, x);
        if (l <= 0 || strength(y, x) < 0.8 * peak[static_cast<std::size_t>(l)]) continue;
        sum[static_cast<std::size_t>(l)] += cv::Point2d(win.x + x, win.y + y);
        ++count[static_cast<std::size_t>(l)];
      }
    cv::Point2f start(0, 0);
    double nearest = std::numeric_limits<double>::infinity();
    for (int l = 1; l < regions; ++l) {
      const auto li = static_cast<std::size_t>(l);
      if (count[li] == 0) continue;
      const cv::Point2d c = sum[li] / count[li];
      const double d = cv::norm(c - cv::Point2d(base[i]));
      if (d < nearest) {
        nearest = d;
        start = cv::Point2f(static_cast<float>(c.x), static_cast<float>(c.y));
      }
    }
    if (!std::isfinite(nearest)) continue;
    std::vector<cv::Point2f> p{start};
    for (int pass = 0; pass < 2; ++pass)  // the second from where the first ended
      cv::cornerSubPix(grey, p, cv::Size(half, half), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.01));
    const cv::Point2f off = p[0] - base[i];
    const double limit = window + 1.0;
    if (std::abs(double(off.x)) > limit || std::abs(double(off.y)) > limit) continue;
    if (saddleContrast(grey, p[0], arm) < options.min_contrast) continue;
    m.points[i] = p[0];
    m.found[i] = true;
  }
  return m;
}

double Dislocation::shadowFraction() const {
  return corners_total > 0 ? static_cast<double>(corners_shadow) / corners_total : 0.0;
}

Dislocation cornerDislocation(const std::vector<cv::Point2f>& base,
                              const CornerMeasurement& measured, const std::vector<bool>& lit,
                              double min_coverage) {
  if (measured.points.size() != base.size() || measured.found.size() != base.size())
    throw InvalidInput("corner dislocation: the measurement does not match the base corners");
  if (!lit.empty() && lit.size() != base.size())
    throw InvalidInput("corner dislocation: " + std::to_string(lit.size()) + " lit flags for " +
                       std::to_string(base.size()) + " base corners");
  if (!(min_coverage > 0.0 && min_coverage <= 1.0))
    throw InvalidInput("corner dislocation: min_coverage must be in (0, 1]");
  Dislocation d;
  d.corners_total = static_cast<int>(base.size());
  std::vector<double> errors;
  for (std::size_t i = 0; i < base.size(); ++i) {
    if (!lit.empty() && !lit[i]) {
      ++d.corners_shadow;
      if (measured.found[i]) ++d.shadow_found;
      continue;
    }
    ++d.corners_lit;
    if (measured.found[i]) errors.push_back(cv::norm(measured.points[i] - base[i]));
  }
  d.corners_found = static_cast<int>(errors.size());
  if (!errors.empty()) {
    double sum = 0.0;
    for (const double e : errors) sum += e;
    d.mean_px = sum / static_cast<double>(errors.size());
    std::sort(errors.begin(), errors.end());
    const auto rank =
        static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(errors.size())));
    d.p95_px = errors[std::max<std::size_t>(rank, 1) - 1];
    d.max_px = errors.back();
  }
  d.coverage = d.corners_lit > 0 ? static_cast<double>(d.corners_found) / d.corners_lit : 0.0;
  d.failed = d.corners_lit == 0 || d.coverage < min_coverage;
  return d;
}

}  // namespace air

#include "eval/corner_dislocation.hpp"

#include <algorithm>
#include <cmath>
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

}  // namespace

std::string CornerSearchOptions::invalidReason() const {
  if (inner_cols < 2 || inner_rows < 2) return "inner_cols/inner_rows: need at least 2 x 2";
  if (!(search_radius_px >= 2.0)) return "search_radius_px: must be at least 2 pixels";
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

  if (options.try_whole_board) {
    // Only where the board can be: the base corners' box plus the outer squares and as much
    // again, for an uncorrected board that lies well off its base (the detector's cost grows
    // with the area it searches).
    const cv::Rect box = cv::boundingRect(base);
    const int pad =
        static_cast<int>(std::ceil(kWholeBoardReach * square + options.search_radius_px));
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
      if (meanDistance(best, base) <= kWholeBoardReach * square + options.search_radius_px) {
        m.points = best;
        m.found.assign(total, true);
        m.whole_board = true;
        return m;
      }
    }
  }

  // Corner by corner: subpixel saddle search started at the base position, accepted when it
  // converges within the radius onto a real X-junction.
  const int half =
      std::max(2, static_cast<int>(std::lround(std::min(options.search_radius_px, 0.25 * square))));
  const float arm = static_cast<float>(std::max(1.5, 0.2 * square));
  const cv::Rect inside(half + 1, half + 1, grey.cols - 2 * half - 2, grey.rows - 2 * half - 2);
  for (std::size_t i = 0; i < total; ++i) {
    if (!inside.contains(cv::Point(cvRound(base[i].x), cvRound(base[i].y)))) continue;
    std::vector<cv::Point2f> p{base[i]};
    cv::cornerSubPix(grey, p, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.01));
    // A second pass from where the first ended: the window may have started off the corner.
    cv::cornerSubPix(grey, p, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.01));
    if (cv::norm(p[0] - base[i]) > options.search_radius_px) continue;
    if (saddleContrast(grey, p[0], arm) < options.min_contrast) continue;
    m.points[i] = p[0];
    m.found[i] = true;
  }
  return m;
}

Dislocation cornerDislocation(const std::vector<cv::Point2f>& base,
                              const CornerMeasurement& measured, double min_found_fraction) {
  if (measured.points.size() != base.size() || measured.found.size() != base.size())
    throw InvalidInput("corner dislocation: the measurement does not match the base corners");
  Dislocation d;
  d.corners_total = static_cast<int>(base.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < base.size(); ++i) {
    if (!measured.found[i]) continue;
    const double e = cv::norm(measured.points[i] - base[i]);
    sum += e;
    d.max_px = std::max(d.max_px, e);
    ++d.corners_found;
  }
  d.mean_px = d.corners_found > 0 ? sum / d.corners_found : 0.0;
  d.failed = d.corners_total == 0 ||
             static_cast<double>(d.corners_found) < min_found_fraction * d.corners_total;
  return d;
}

}  // namespace air

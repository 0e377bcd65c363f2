#pragma once
// Small, dependency-free plots (OpenCV drawing) for reports: bars, lines and vector maps, with
// titles, axis labels and units. Each writes a PNG.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace air::report {

struct Series {
  std::string name;
  std::vector<double> values;
  cv::Scalar color{200, 90, 30};  ///< BGR
};

/// Bars, one per label, grouped by series; a dashed line at `threshold` when > 0.
cv::Mat barChart(const std::string& title, const std::string& y_label,
                 const std::vector<std::string>& labels, const std::vector<Series>& series,
                 double threshold = 0.0, const std::string& threshold_label = "");

/// Curves of y against x (each series' values against `x`, same length): the first series as
/// dots (measurements), the rest as lines (fits); a zero line when the range crosses it.
cv::Mat xyChart(const std::string& title, const std::string& x_label, const std::string& y_label,
                const std::vector<double>& x, const std::vector<Series>& series);

/// Residual vectors drawn at their image positions over an image of `size`, scaled by `gain`.
cv::Mat vectorMap(const std::string& title, cv::Size size, const std::vector<cv::Point2f>& at,
                  const std::vector<cv::Point2f>& vec, double gain);

/// Writes a PNG; throws air::FileError naming the path on failure.
void savePng(const std::string& path, const cv::Mat& image);

}  // namespace air::report

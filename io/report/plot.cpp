#include "report/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "geometry/errors.hpp"

namespace air::report {

namespace {

const cv::Scalar kInk(40, 40, 40);
const cv::Scalar kGrid(225, 225, 225);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45,
          const cv::Scalar& color = kInk, int thickness = 1) {
  cv::putText(img, s, at, kFont, scale, color, thickness, cv::LINE_AA);
}

std::string number(double v) {
  char buf[32];
  const int decimals = std::abs(v) >= 100 ? 0 : std::abs(v) >= 1 ? 2 : 3;
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

}  // namespace

cv::Mat xyChart(const std::string& title, const std::string& x_label, const std::string& y_label,
                const std::vector<double>& x, const std::vector<Series>& series) {
  const int width = 720;
  const int height = 420;
  const cv::Rect plot(70, 50, width - 110, height - 130);
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  text(img, title, {10, 25}, 0.55, kInk, 1);
  if (x.empty()) return img;
  const double x0 = *std::min_element(x.begin(), x.end());
  double x1 = *std::max_element(x.begin(), x.end());
  if (!(x1 > x0)) x1 = x0 + 1.0;
  double y0 = 1e300;
  double y1 = -1e300;
  for (const Series& s : series)
    for (double v : s.values)
      if (std::isfinite(v)) {
        y0 = std::min(y0, v);
        y1 = std::max(y1, v);
      }
  if (!(y1 >= y0)) y0 = -1.0, y1 = 1.0;
  const double pad = std::max(1e-9, 0.1 * (y1 - y0));
  y0 -= pad;
  y1 += pad;
  const auto px = [&](double xv, double yv) {
    return cv::Point(
        plot.x + static_cast<int>(std::lround((xv - x0) / (x1 - x0) * plot.width)),
        plot.y + plot.height - static_cast<int>(std::lround((yv - y0) / (y1 - y0) * plot.height)));
  };
  for (int i = 0; i <= 5; ++i) {
    const double yv = y0 + (y1 - y0) * i / 5.0;
    const int y = px(x0, yv).y;
    cv::line(img, {plot.x, y}, {plot.x + plot.width, y}, kGrid, 1);
    text(img, number(yv), {5, y + 4}, 0.4);
    const double xv = x0 + (x1 - x0) * i / 5.0;
    const int xp = px(xv, y0).x;
    cv::line(img, {xp, plot.y}, {xp, plot.y + plot.height}, kGrid, 1);
    text(img, number(xv), {xp - 14, plot.y + plot.height + 18}, 0.4);
  }
  if (y0 < 0.0 && y1 > 0.0) cv::line(img, px(x0, 0.0), px(x1, 0.0), cv::Scalar(150, 150, 150), 1);
  cv::rectangle(img, plot, kInk, 1);
  text(img, y_label, {5, plot.y - 10}, 0.42);
  text(img, x_label, {plot.x + plot.width / 2 - 40, plot.y + plot.height + 40}, 0.42);
  for (std::size_t k = 0; k < series.size(); ++k) {
    const Series& s = series[k];
    const std::size_t n = std::min(s.values.size(), x.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (k == 0) {
        cv::circle(img, px(x[i], s.values[i]), 3, s.color, cv::FILLED, cv::LINE_AA);
      } else if (i > 0) {
        cv::line(img, px(x[i - 1], s.values[i - 1]), px(x[i], s.values[i]), s.color, 2,
                 cv::LINE_AA);
      }
    }
    const int ly = plot.y + plot.height + 62;
    const int lx = 20 + static_cast<int>(k) * 330;
    if (k == 0)
      cv::circle(img, {lx + 8, ly - 4}, 3, s.color, cv::FILLED, cv::LINE_AA);
    else
      cv::line(img, {lx, ly - 4}, {lx + 16, ly - 4}, s.color, 2, cv::LINE_AA);
    text(img, s.name, {lx + 22, ly}, 0.42);
  }
  return img;
}

cv::Mat barChart(const std::string& title, const std::string& y_label,
                 const std::vector<std::string>& labels, const std::vector<Series>& series,
                 double threshold, const std::string& threshold_label) {
  const int n = static_cast<int>(labels.size());
  const int width =
      std::max(640, 90 + n * 26 * std::max<int>(1, static_cast<int>(series.size())) + 40);
  const int height = 480;
  const cv::Rect plot(70, 50, width - 110, height - 220);
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  text(img, title, {10, 25}, 0.6, kInk, 1);
  double top = threshold * 1.2;
  for (const Series& s : series)
    for (double v : s.values) top = std::max(top, v);
  if (!(top > 0)) top = 1.0;
  top *= 1.1;
  for (int i = 0; i <= 5; ++i) {
    const int y = plot.y + plot.height - i * plot.height / 5;
    cv::line(img, {plot.x, y}, {plot.x + plot.width, y}, kGrid, 1);
    text(img, number(top * i / 5.0), {5, y + 4}, 0.4);
  }
  text(img, y_label, {5, plot.y - 10}, 0.42);
  const int groups = std::max(1, n);
  const double gw = static_cast<double>(plot.width) / groups;
  const int ns = std::max<int>(1, static_cast<int>(series.size()));
  for (int g = 0; g < n; ++g) {
    for (int k = 0; k < ns && k < static_cast<int>(series.size()); ++k) {
      const Series& s = series[static_cast<size_t>(k)];
      if (g >= static_cast<int>(s.values.size())) continue;
      const double v = std::max(0.0, s.values[static_cast<size_t>(g)]);
      const int x0 = plot.x + static_cast<int>(g * gw + gw * 0.1 + k * gw * 0.8 / ns);
      const int x1 = plot.x + static_cast<int>(g * gw + gw * 0.1 + (k + 1) * gw * 0.8 / ns) - 1;
      const int y = plot.y + plot.height - static_cast<int>(v / top * plot.height);
      cv::rectangle(img, cv::Point(x0, y), cv::Point(std::max(x0, x1), plot.y + plot.height),
                    s.color, cv::FILLED);
    }
    // Rotated labels are not available in OpenCV: write short labels below, every few bars.
    const int every = std::max(1, n / 16);
    if (g % every == 0) {
      cv::Mat label(18, 150, CV_8UC3, cv::Scalar(255, 255, 255));
      text(label, labels[static_cast<size_t>(g)].substr(0, 22), {0, 13}, 0.38);
      cv::Mat rotated;  // reads top to bottom, starting at the axis
      cv::rotate(label, rotated, cv::ROTATE_90_CLOCKWISE);
      const int x = plot.x + static_cast<int>(g * gw + gw / 2) - 5;
      const cv::Rect dst(x, plot.y + plot.height + 4, rotated.cols,
                         std::min(rotated.rows, height - plot.y - plot.height - 6));
      if ((dst & cv::Rect(0, 0, width, height)) == dst)
        rotated(cv::Rect(0, 0, dst.width, dst.height)).copyTo(img(dst));
    }
  }
  cv::rectangle(img, plot, kInk, 1);
  if (threshold > 0) {
    const int y = plot.y + plot.height - static_cast<int>(threshold / top * plot.height);
    for (int x = plot.x; x < plot.x + plot.width; x += 12)
      cv::line(img, {x, y}, {x + 6, y}, {0, 0, 200}, 1);
    text(img, threshold_label, {plot.x + plot.width - 180, y - 5}, 0.4, {0, 0, 200});
  }
  int lx = plot.x;
  for (const Series& s : series) {
    cv::rectangle(img, cv::Rect(lx, 33, 12, 10), s.color, cv::FILLED);
    text(img, s.name, {lx + 16, 43}, 0.4);
    lx += 30 + static_cast<int>(s.name.size()) * 8;
  }
  return img;
}

cv::Mat vectorMap(const std::string& title, cv::Size size, const std::vector<cv::Point2f>& at,
                  const std::vector<cv::Point2f>& vec, double gain) {
  const double scale = 900.0 / std::max(size.width, size.height);
  const int w = static_cast<int>(size.width * scale);
  const int h = static_cast<int>(size.height * scale);
  cv::Mat img(h + 60, w + 20, CV_8UC3, cv::Scalar(255, 255, 255));
  text(img, title, {10, 22}, 0.55);
  char legend[96];
  std::snprintf(legend, sizeof(legend), "arrows x%.0f (a 1 px error is %.0f px long)", gain,
                gain * scale);
  text(img, legend, {10, 44}, 0.42);
  const cv::Point origin(10, 50);
  cv::rectangle(img, origin, origin + cv::Point(w, h), kInk, 1);
  for (size_t i = 0; i < at.size() && i < vec.size(); ++i) {
    const cv::Point2f p = at[i] * static_cast<float>(scale) + cv::Point2f(origin);
    const cv::Point2f q = p + vec[i] * static_cast<float>(gain * scale);
    const double len = cv::norm(vec[i]);
    const cv::Scalar color = len < 0.3   ? cv::Scalar(60, 160, 60)
                             : len < 1.0 ? cv::Scalar(0, 140, 230)
                                         : cv::Scalar(0, 0, 210);
    cv::circle(img, p, 2, color, cv::FILLED, cv::LINE_AA);
    cv::arrowedLine(img, p, q, color, 1, cv::LINE_AA, 0, 0.2);
  }
  return img;
}

void savePng(const std::string& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw FileError(path, "", std::string("cannot be written: ") + e.err);
  }
  if (!ok) throw FileError(path, "", "cannot be written");
}

}  // namespace air::report

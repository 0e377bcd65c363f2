#include "projection/predistortion_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/errors.hpp"
#include "projection/image_sampling.hpp"

namespace air {

namespace {

// OpenCV's distortion (k1 k2 p1 p2 k3 k4 k5 k6) with its analytic Jacobian: Newton with it
// converges in 2-4 steps, where the numeric one of PinholeCamera costs 3 extra evaluations each.
struct Lens {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0, k4 = 0, k5 = 0, k6 = 0;

  explicit Lens(const std::vector<double>& d) {
    double* c[8] = {&k1, &k2, &p1, &p2, &k3, &k4, &k5, &k6};
    for (std::size_t i = 0; i < d.size() && i < 8; ++i) *c[i] = d[i];
  }

  void distort(double x, double y, double& xd, double& yd, Eigen::Matrix2d& j) const {
    const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
    const double num = 1.0 + k1 * r2 + k2 * r4 + k3 * r6;
    const double den = 1.0 + k4 * r2 + k5 * r4 + k6 * r6;
    const double radial = num / den;
    const double dnum = k1 + 2.0 * k2 * r2 + 3.0 * k3 * r4;
    const double dden = k4 + 2.0 * k5 * r2 + 3.0 * k6 * r4;
    const double dradial = (dnum * den - num * dden) / (den * den);  // d radial / d r2
    xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
    j(0, 0) = radial + 2.0 * x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x;
    j(0, 1) = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
    j(1, 0) = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
    j(1, 1) = radial + 2.0 * y * y * dradial + 6.0 * p1 * y + 2.0 * p2 * x;
  }

  // Ideal normalised point whose distortion is (xd, yd), from the start (x, y); false when
  // Newton does not converge (outside the polynomial's invertible region).
  bool undistort(double xd, double yd, double& x, double& y) const {
    for (int it = 0; it < 20; ++it) {
      double fx = 0, fy = 0;
      Eigen::Matrix2d j;
      distort(x, y, fx, fy, j);
      fx -= xd;
      fy -= yd;
      if (fx * fx + fy * fy < 1e-24) return true;
      const double det = j(0, 0) * j(1, 1) - j(0, 1) * j(1, 0);
      if (!(std::abs(det) > 1e-12)) return false;
      x -= (j(1, 1) * fx - j(0, 1) * fy) / det;
      y -= (-j(1, 0) * fx + j(0, 0) * fy) / det;
      if (!std::isfinite(x) || !std::isfinite(y)) return false;
    }
    double fx = 0, fy = 0;
    Eigen::Matrix2d j;
    distort(x, y, fx, fy, j);
    // 1e-10 normalised is about 1e-7 px at any real focal length.
    return std::hypot(fx - xd, fy - yd) < 1e-10;
  }
};

bool sameCamera(const PinholeCamera& a, const PinholeCamera& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && a.dist == b.dist;
}

}  // namespace

PredistortionMap::PredistortionMap(const PinholeCamera& projector) : projector_(projector) {
  if (const std::string why = projector.invalidReason(); !why.empty())
    throw InvalidInput("PredistortionMap: projector " + why);
  ideal_ = projector;
  ideal_.dist.clear();
  const int w = projector.width, h = projector.height;
  map_.create(h, w, CV_32FC2);
  identity_ = !projector.hasDistortion();
  if (identity_) {
    for (int v = 0; v < h; ++v) {
      cv::Vec2f* row = map_.ptr<cv::Vec2f>(v);
      for (int u = 0; u < w; ++u) row[u] = cv::Vec2f(static_cast<float>(u), static_cast<float>(v));
    }
    return;
  }

  // Ideal pixel of every panel pixel (double), then the canvas that holds them all.
  cv::Mat ideal(h, w, CV_64FC2);
  const Lens lens(projector.dist);
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      cv::Vec2d* row = ideal.ptr<cv::Vec2d>(v);
      const double yd = (v - projector.cy) / projector.fy;
      double x = (0 - projector.cx) / projector.fx, y = yd;
      for (int u = 0; u < w; ++u) {
        const double xd = (u - projector.cx) / projector.fx;
        // Warm start from the left neighbour; restart from the distorted point if it failed.
        double sx = x, sy = y;
        bool ok = lens.undistort(xd, yd, sx, sy);
        if (!ok) {
          sx = xd;
          sy = yd;
          ok = lens.undistort(xd, yd, sx, sy);
        }
        if (ok) {
          x = sx;
          y = sy;
          row[u] = cv::Vec2d(projector.fx * sx + projector.cx, projector.fy * sy + projector.cy);
        } else {
          row[u] = cv::Vec2d(std::numeric_limits<double>::quiet_NaN(), 0.0);
        }
      }
    }
  });

  double x0 = 0.0, x1 = w - 1.0, y0 = 0.0, y1 = h - 1.0;
  for (int v = 0; v < h; ++v) {
    const cv::Vec2d* row = ideal.ptr<cv::Vec2d>(v);
    for (int u = 0; u < w; ++u) {
      if (std::isnan(row[u][0])) continue;
      x0 = std::min(x0, row[u][0]);
      x1 = std::max(x1, row[u][0]);
      y0 = std::min(y0, row[u][1]);
      y1 = std::max(y1, row[u][1]);
    }
  }
  // One pixel beyond the extremes keeps every bilinear neighbour inside; a canvas more than
  // twice the panel would only come from a lens model gone wild, so it is capped there.
  const int left = std::max(static_cast<int>(std::floor(x0)) - 1, -w / 2);
  const int top = std::max(static_cast<int>(std::floor(y0)) - 1, -h / 2);
  const int right = std::min(static_cast<int>(std::ceil(x1)) + 1, w - 1 + w / 2);
  const int bottom = std::min(static_cast<int>(std::ceil(y1)) + 1, h - 1 + h / 2);
  ideal_.width = right - left + 1;
  ideal_.height = bottom - top + 1;
  ideal_.cx = projector.cx - left;
  ideal_.cy = projector.cy - top;
  taps_.resize(static_cast<std::size_t>(w) * h);
  for (int v = 0; v < h; ++v) {
    const cv::Vec2d* src = ideal.ptr<cv::Vec2d>(v);
    cv::Vec2f* dst = map_.ptr<cv::Vec2f>(v);
    for (int u = 0; u < w; ++u) {
      const double mx = src[u][0] - left, my = src[u][1] - top;
      const bool inside = !std::isnan(src[u][0]) && mx >= 0.0 && my >= 0.0 &&
                          mx <= ideal_.width - 1.0 && my <= ideal_.height - 1.0;
      dst[u] = inside ? cv::Vec2f(static_cast<float>(mx), static_cast<float>(my))
                      : cv::Vec2f(kInvalid, kInvalid);
      Tap& t = taps_[static_cast<std::size_t>(v) * w + u];
      if (!inside) continue;
      // The canvas is at least 2 x 2; the last column or row uses weight 1 on its left/top
      // neighbour pair so both neighbours stay inside.
      const auto fx = static_cast<double>(dst[u][0]), fy = static_cast<double>(dst[u][1]);
      const int tx0 = std::min(static_cast<int>(std::floor(fx)), ideal_.width - 2);
      const int ty0 = std::min(static_cast<int>(std::floor(fy)), ideal_.height - 2);
      t.offset = ty0 * ideal_.width + tx0;
      t.wx = static_cast<std::uint16_t>(std::lround((fx - tx0) * 256.0));
      t.wy = static_cast<std::uint16_t>(std::lround((fy - ty0) * 256.0));
    }
  }
}

bool PredistortionMap::builtFor(const PinholeCamera& projector) const {
  return !map_.empty() && sameCamera(projector_, projector);
}

cv::Mat PredistortionMap::apply(const cv::Mat& ideal, const cv::Scalar& background) const {
  cv::Mat out;
  apply(ideal, background, out);
  return out;
}

void PredistortionMap::apply(const cv::Mat& ideal, const cv::Scalar& background,
                             cv::Mat& out) const {
  if (ideal.type() != CV_8UC3 || ideal.cols != ideal_.width || ideal.rows != ideal_.height)
    throw InvalidInput("PredistortionMap::apply: the ideal image must be 8-bit BGR " +
                       std::to_string(ideal_.width) + "x" + std::to_string(ideal_.height));
  if (identity_) {  // no lens distortion: the panel shows the ideal image as it is
    ideal.copyTo(out);
    return;
  }
  out.create(map_.rows, map_.cols, CV_8UC3);
  const std::uint8_t bg[3] = {projection_detail::toByte(static_cast<float>(background[0])),
                              projection_detail::toByte(static_cast<float>(background[1])),
                              projection_detail::toByte(static_cast<float>(background[2]))};
  // Taps index a continuous canvas.
  const cv::Mat canvas = ideal.isContinuous() ? ideal : ideal.clone();
  const std::uint8_t* src = canvas.data;
  const std::ptrdiff_t row_step = 3 * static_cast<std::ptrdiff_t>(ideal_.width);
  cv::parallel_for_(cv::Range(0, map_.rows), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      const Tap* tap = taps_.data() + static_cast<std::size_t>(v) * map_.cols;
      std::uint8_t* o = out.ptr<std::uint8_t>(v);
      for (int u = 0; u < map_.cols; ++u, o += 3) {
        const Tap t = tap[u];
        if (t.offset < 0) {
          o[0] = bg[0];
          o[1] = bg[1];
          o[2] = bg[2];
          continue;
        }
        const std::uint8_t* p0 = src + 3 * static_cast<std::ptrdiff_t>(t.offset);
        const std::uint8_t* p1 = p0 + row_step;
        projection_detail::blend8u3(p0, p0 + 3, p1, p1 + 3, t.wx, t.wy, o);
      }
    }
  });
}

}  // namespace air

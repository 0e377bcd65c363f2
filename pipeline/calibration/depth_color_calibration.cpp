#include "calibration/depth_color_calibration.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/imgproc.hpp>

#include "calibration/camera_projection.hpp"
#include "calibration/chessboard.hpp"
#include "geometry/errors.hpp"
#include "geometry/pose.hpp"

namespace air {

namespace {

using Pose6 = std::array<double, 6>;  // angle-axis, translation

Pose6 toParams(const Eigen::Isometry3d& t) {
  const Eigen::Vector3d r = rotationVectorOf(t.linear());
  return {r(0), r(1), r(2), t.translation()(0), t.translation()(1), t.translation()(2)};
}

Eigen::Isometry3d fromParams(const Pose6& p) {
  return poseFromRotationVector({p[0], p[1], p[2]}, {p[3], p[4], p[5]});
}

/// A board corner seen by the colour camera: the board pose is the unknown.
struct ColorCornerCost {
  ColorCornerCost(const cv::Point2f& uv, const cv::Point3f& obj, const PinholeCamera* cam,
                  double sigma)
      : u(static_cast<double>(uv.x)),
        v(static_cast<double>(uv.y)),
        o{static_cast<double>(obj.x), static_cast<double>(obj.y), static_cast<double>(obj.z)},
        camera(cam),
        inv_sigma(1.0 / sigma) {}
  template <typename T>
  bool operator()(const T* color_from_board, T* res) const {
    const T xb[3] = {T(o[0]), T(o[1]), T(o[2])};
    T xc[3];
    ceres::AngleAxisRotatePoint(color_from_board, xb, xc);
    for (int i = 0; i < 3; ++i) xc[i] += color_from_board[3 + i];
    const double k[4] = {camera->fx, camera->fy, camera->cx, camera->cy};
    T uv[2];
    projectWithDistortion(k, camera->dist, xc, uv);
    res[0] = (uv[0] - u) * inv_sigma;
    res[1] = (uv[1] - v) * inv_sigma;
    return true;
  }
  double u, v;
  double o[3];
  const PinholeCamera* camera;
  double inv_sigma;
};

/// A depth pixel on the board: its point, through the depth camera (k = fx fy cx cy, d = k1 k2,
/// prism = s1..s4; p1 p2 k3 kept as started) and color_from_depth, must lie on the board's plane
/// (board z = 0). Its depth has the square colour's offset and the range bias taken out: the bias
/// at its depth is w0..w3 (the Fourier terms at its depth) times the coefficients c0..c3 (mm).
struct DepthPlaneCost {
  DepthPlaneCost(double u_, double v_, double z_, double p1_, double p2_, double k3_, double sigma,
                 const double weights[4])
      : u(u_),
        v(v_),
        z(z_),
        p1(p1_),
        p2(p2_),
        k3(k3_),
        inv_sigma(1.0 / sigma),
        w{weights[0], weights[1], weights[2], weights[3]} {}
  template <typename T>
  bool operator()(const T* k, const T* d, const T* prism, const T* color_from_depth,
                  const T* color_from_board, const T* offset, const T* c0, const T* c1, const T* c2,
                  const T* c3, T* res) const {
    // Undistort the pixel (fixed-point iteration, as cv::undistortPoints; exact for Jets too).
    const T xd = (T(u) - k[2]) / k[0];
    const T yd = (T(v) - k[3]) / k[1];
    T x = xd;
    T y = yd;
    for (int i = 0; i < 10; ++i) {
      const T r2 = x * x + y * y;
      const T radial = T(1.0) + d[0] * r2 + d[1] * r2 * r2 + T(k3) * r2 * r2 * r2;
      const T dx =
          T(2.0 * p1) * x * y + T(p2) * (r2 + T(2.0) * x * x) + prism[0] * r2 + prism[1] * r2 * r2;
      const T dy =
          T(p1) * (r2 + T(2.0) * y * y) + T(2.0 * p2) * x * y + prism[2] * r2 + prism[3] * r2 * r2;
      x = (xd - dx) / radial;
      y = (yd - dy) / radial;
    }
    // The depth with its offset for this square colour and the range bias taken out.
    const T bias_mm = T(w[0]) * c0[0] + T(w[1]) * c1[0] + T(w[2]) * c2[0] + T(w[3]) * c3[0];
    const T zc = T(z) - offset[0] - T(1e-3) * bias_mm;
    const T pd[3] = {x * zc, y * zc, zc};
    T pc[3];
    ceres::AngleAxisRotatePoint(color_from_depth, pd, pc);
    for (int i = 0; i < 3; ++i) pc[i] += color_from_depth[3 + i] - color_from_board[3 + i];
    // Into the board frame: the inverse rotation of color_from_board.
    const T inverse[3] = {-color_from_board[0], -color_from_board[1], -color_from_board[2]};
    T pb[3];
    ceres::AngleAxisRotatePoint(inverse, pc, pb);
    // The residual in the measurement's own units: how much farther along its ray the pixel read
    // than where the ray meets the plane (the point's distance off the plane over the rate at which
    // it moves off the plane with its depth). The point-to-plane distance itself scales the depth's
    // noise with the ray's slant, which the parameters change: least squares would then turn the
    // rays to slant more (errors in variables: on 1.5 mm noise it put the common offset 0.2 mm
    // and the depth focal 0.015 % off).
    const T ray[3] = {x, y, T(1.0)};
    T rc[3];
    ceres::AngleAxisRotatePoint(color_from_depth, ray, rc);
    T rb[3];
    ceres::AngleAxisRotatePoint(inverse, rc, rb);
    T slope = rb[2];
    if (ceres::abs(slope) < T(0.05)) slope = slope < T(0.0) ? T(-0.05) : T(0.05);
    res[0] = pb[2] / slope * T(inv_sigma);
    return true;
  }
  double u, v, z, p1, p2, k3, inv_sigma;
  double w[4];
};

/// A board corner seen in the depth camera's infrared image: through color_from_depth and the
/// depth lens (k = fx fy cx cy, d = k1 k2, prism = s1..s4; p1 p2 k3 kept as started), the board
/// pose the colour corners share.
struct IrCornerCost {
  IrCornerCost(const cv::Point2f& uv, const cv::Point3f& obj, double p1_, double p2_, double k3_,
               double sigma)
      : u(static_cast<double>(uv.x)),
        v(static_cast<double>(uv.y)),
        o{static_cast<double>(obj.x), static_cast<double>(obj.y), static_cast<double>(obj.z)},
        p1(p1_),
        p2(p2_),
        k3(k3_),
        inv_sigma(1.0 / sigma) {}
  template <typename T>
  bool operator()(const T* k, const T* d, const T* prism, const T* color_from_depth,
                  const T* color_from_board, T* res) const {
    const T xb[3] = {T(o[0]), T(o[1]), T(o[2])};
    T xc[3];
    ceres::AngleAxisRotatePoint(color_from_board, xb, xc);
    for (int i = 0; i < 3; ++i) xc[i] += color_from_board[3 + i] - color_from_depth[3 + i];
    // Into the depth frame: the inverse rotation of color_from_depth.
    const T inverse[3] = {-color_from_depth[0], -color_from_depth[1], -color_from_depth[2]};
    T xd[3];
    ceres::AngleAxisRotatePoint(inverse, xc, xd);
    const T x = xd[0] / xd[2];
    const T y = xd[1] / xd[2];
    const T r2 = x * x + y * y;
    const T radial = T(1.0) + d[0] * r2 + d[1] * r2 * r2 + T(k3) * r2 * r2 * r2;
    const T xx = x * radial + T(2.0 * p1) * x * y + T(p2) * (r2 + T(2.0) * x * x) + prism[0] * r2 +
                 prism[1] * r2 * r2;
    const T yy = y * radial + T(p1) * (r2 + T(2.0) * y * y) + T(2.0 * p2) * x * y + prism[2] * r2 +
                 prism[3] * r2 * r2;
    res[0] = (k[0] * xx + k[2] - T(u)) * T(inv_sigma);
    res[1] = (k[1] * yy + k[3] - T(v)) * T(inv_sigma);
    return true;
  }
  double u, v;
  double o[3];
  double p1, p2, k3, inv_sigma;
};

/// The thin-prism terms' Gaussian prior (in the residuals' units, sigmas).
struct PrismPrior {
  double inv_sigma;
  template <typename T>
  bool operator()(const T* prism, T* res) const {
    for (int i = 0; i < 4; ++i) res[i] = prism[i] * T(inv_sigma);
    return true;
  }
};

struct Sample {
  double u, v, z;
  int parity;  // the board square's colour, (column + row) mod 2
};

/// Depth pixels inside the board's inner-corner grid as `start` sees it, on a regular grid.
std::vector<Sample> boardSamples(const DepthBoardView& view,
                                 const Eigen::Isometry3d& color_from_board,
                                 const RgbdIntrinsics& start, const DepthColorOptions& o) {
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const cv::Point3f& p : view.object_points) {
    x0 = std::min(x0, static_cast<double>(p.x));
    x1 = std::max(x1, static_cast<double>(p.x));
    y0 = std::min(y0, static_cast<double>(p.y));
    y1 = std::max(y1, static_cast<double>(p.y));
  }
  const Eigen::Isometry3d depth_from_board = start.color_from_depth.inverse() * color_from_board;
  const Eigen::Isometry3d board_from_depth = depth_from_board.inverse();
  // The square size: the object points are a row-major grid of inner corners.
  const double square =
      view.object_points.size() > 1
          ? std::hypot(static_cast<double>(view.object_points[1].x - view.object_points[0].x),
                       static_cast<double>(view.object_points[1].y - view.object_points[0].y))
          : 0.0;
  std::vector<cv::Point> polygon;
  for (const auto& [bx, by] : {std::pair{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}) {
    const Eigen::Vector3d p = depth_from_board * Eigen::Vector3d(bx, by, 0.0);
    if (p.z() <= 0.05) return {};
    const Eigen::Vector2d px = start.depth.project(p);
    polygon.emplace_back(static_cast<int>(std::lround(px.x())),
                         static_cast<int>(std::lround(px.y())));
  }
  cv::Mat mask(view.depth.size(), CV_8U, cv::Scalar(0));
  cv::fillConvexPoly(mask, polygon, cv::Scalar(255));
  if (o.erode_px > 0)
    cv::erode(mask, mask,
              cv::getStructuringElement(cv::MORPH_RECT,
                                        cv::Size(2 * o.erode_px + 1, 2 * o.erode_px + 1)));
  const int inside = cv::countNonZero(mask);
  if (inside == 0) return {};
  // The share of pixels the square-edge margin keeps, so that about samples_per_view remain.
  const double kept = o.estimate_print_offsets
                          ? std::pow(std::max(0.05, 1.0 - 2.0 * o.square_edge_margin), 2.0)
                          : 1.0;
  const int stride = std::max(1, static_cast<int>(std::floor(std::sqrt(
                                     kept * double(inside) / std::max(1, o.samples_per_view)))));
  std::vector<Sample> out;
  for (int r = 0; r < mask.rows; r += stride)
    for (int c = 0; c < mask.cols; c += stride) {
      if (!mask.at<std::uint8_t>(r, c)) continue;
      const float z = view.depth.at<float>(r, c);
      if (!(z > 0.0f) || !std::isfinite(z)) continue;
      // Where the pixel's ray meets the board, as the starting model sees it: which square.
      int parity = 0;
      if (square > 0.0) {
        const Eigen::Vector3d ray =
            board_from_depth.linear() * start.depth.rayThrough({double(c), double(r)});
        const Eigen::Vector3d& origin = board_from_depth.translation();
        if (std::abs(ray.z()) < 1e-9) continue;
        const Eigen::Vector3d hit = origin - (origin.z() / ray.z()) * ray;
        const double qx = hit.x() / square;
        const double qy = hit.y() / square;
        const double ex = qx - std::floor(qx);
        const double ey = qy - std::floor(qy);
        if (o.estimate_print_offsets &&
            std::min({ex, 1.0 - ex, ey, 1.0 - ey}) < o.square_edge_margin)
          continue;
        const long cell = static_cast<long>(std::floor(qx)) + static_cast<long>(std::floor(qy));
        parity = static_cast<int>(((cell % 2) + 2) % 2);
      }
      out.push_back({double(c), double(r), double(z), parity});
    }
  return out;
}

/// Signed point-to-plane distance of a depth sample under a model (metres), its depth less
/// `offset` (metres).
double planeDistance(const Sample& s, const PinholeCamera& depth,
                     const Eigen::Isometry3d& color_from_depth,
                     const Eigen::Isometry3d& color_from_board, double offset = 0.0) {
  const Eigen::Vector3d p = depth.unproject({s.u, s.v}, s.z - offset);
  return (color_from_board.inverse() * color_from_depth * p).z();
}

/// A number with two decimals, for the notes.
std::string f2(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f", v);
  return buf;
}

double orientationSpreadDeg(const std::vector<Eigen::Isometry3d>& poses) {
  double spread = 0.0;
  for (size_t i = 0; i < poses.size(); ++i)
    for (size_t j = i + 1; j < poses.size(); ++j) {
      const Eigen::Vector3d a = poses[i].linear().col(2);
      const Eigen::Vector3d b = poses[j].linear().col(2);
      spread = std::max(spread, radToDeg(std::acos(std::clamp(a.dot(b), -1.0, 1.0))));
    }
  return spread;
}

}  // namespace

std::string DepthColorOptions::invalidReason() const {
  if (samples_per_view < 10) return "samples_per_view: at least 10";
  if (erode_px < 0) return "erode_px: must not be negative";
  if (!(square_edge_margin >= 0.0 && square_edge_margin < 0.45))
    return "square_edge_margin: must be in [0, 0.45) (a fraction of a square)";
  if (!(color_sigma_px > 0.0)) return "color_sigma_px: must be positive";
  if (!(depth_sigma_m > 0.0)) return "depth_sigma_m: must be positive";
  if (!(huber_sigmas > 0.0)) return "huber_sigmas: must be positive";
  if (!(ir_sigma_px > 0.0)) return "ir_sigma_px: must be positive";
  if (!(max_ir_start_error_px > 0.0)) return "max_ir_start_error_px: must be positive";
  if (!(correction_period_m >= 0.0)) return "correction_period_m: must not be negative";
  if (correction_harmonics < 1 || correction_harmonics > 2) return "correction_harmonics: 1 or 2";
  if (!(min_correction_mm >= 0.0)) return "min_correction_mm: must not be negative";
  if (min_views < 3) return "min_views: at least 3";
  if (min_samples_per_view < 10) return "min_samples_per_view: at least 10";
  return {};
}

DepthColorResult calibrateDepthToColor(const std::vector<DepthBoardView>& views,
                                       const PinholeCamera& color, const RgbdIntrinsics& start,
                                       const DepthColorOptions& o) {
  if (const std::string why = o.invalidReason(); !why.empty())
    throw InvalidInput("depth-colour calibration: options: " + why);
  if (const std::string why = start.depth.invalidReason(); !why.empty())
    throw InvalidInput("depth-colour calibration: the starting depth camera: " + why);

  DepthColorResult out;
  std::vector<const DepthBoardView*> used;
  std::vector<Eigen::Isometry3d> boards;
  std::vector<std::vector<Sample>> samples;
  for (const DepthBoardView& v : views) {
    if (v.depth.empty() || v.depth.type() != CV_32FC1) {
      out.rejected.push_back(v.label + ": no depth image");
      continue;
    }
    if (v.object_points.size() < 4 || v.object_points.size() != v.color_points.size()) {
      out.rejected.push_back(v.label + ": no board corners");
      continue;
    }
    const auto pose = cameraFromBoard(v.cornerPoints(), v.color_points, color);
    if (!pose) {
      out.rejected.push_back(v.label + ": no board pose from the colour corners");
      continue;
    }
    std::vector<Sample> s = boardSamples(v, *pose, start, o);
    if (static_cast<int>(s.size()) < o.min_samples_per_view) {
      out.rejected.push_back(v.label + ": only " + std::to_string(s.size()) +
                             " depth pixels on the board (at least " +
                             std::to_string(o.min_samples_per_view) +
                             "): is it in the depth camera's view and range?");
      continue;
    }
    used.push_back(&v);
    boards.push_back(*pose);
    samples.push_back(std::move(s));
  }
  if (static_cast<int>(used.size()) < o.min_views)
    throw InvalidInput("depth-colour calibration: " + std::to_string(used.size()) +
                       " views have the board in both images, at least " +
                       std::to_string(o.min_views) + " needed" +
                       (out.rejected.empty() ? "" : " (" + out.rejected.front() + ")"));
  if (const double spread = orientationSpreadDeg(boards); spread < o.min_orientation_spread_deg)
    throw InvalidInput("depth-colour calibration: the boards face within " +
                       std::to_string(spread) +
                       " deg of one another; tilt the board more between captures (at least " +
                       std::to_string(o.min_orientation_spread_deg) + " deg)");

  // The starting model's fit, for the report.
  {
    double ss = 0.0;
    int n = 0;
    for (size_t k = 0; k < used.size(); ++k)
      for (const Sample& s : samples[k]) {
        const double e = planeDistance(s, start.depth, start.color_from_depth, boards[k]);
        ss += e * e;
        ++n;
      }
    out.start_depth_rms_mm = 1000.0 * std::sqrt(ss / std::max(1, n));
  }

  std::vector<double> dist = start.depth.dist;
  const bool prism_fitted = o.thin_prism && o.estimate_distortion && o.thin_prism_sigma > 0.0;
  // A model with thin-prism terms keeps its 12 coefficients; a 5-term one grows to 12 when they
  // are fitted (k4..k6 zero), else stays at 5.
  dist.resize(prism_fitted || dist.size() > 5 ? std::size_t{12} : std::size_t{5}, 0.0);
  std::array<double, 4> k = {start.depth.fx, start.depth.fy, start.depth.cx, start.depth.cy};
  std::array<double, 2> d = {dist[0], dist[1]};
  std::array<double, 4> prism = {0.0, 0.0, 0.0, 0.0};
  if (dist.size() == 12) prism = {dist[8], dist[9], dist[10], dist[11]};
  Pose6 cfd = toParams(start.color_from_depth);
  std::vector<Pose6> board_params;
  board_params.reserve(boards.size());
  for (const Eigen::Isometry3d& b : boards) board_params.push_back(toParams(b));
  // Depth offsets of the two square colours (metres), parity 0 and 1; one for both (the first)
  // when the squares' offsets are not estimated.
  std::array<double, 2> offsets = {0.0, 0.0};
  const auto offsetOf = [&o](const Sample& smp) {
    return o.estimate_print_offsets ? static_cast<std::size_t>(smp.parity) : std::size_t{0};
  };
  // The views whose infrared corners join the fit; with enough of them the offset common to both
  // colours is free too (the light one's, else held at 0 as the reference).
  // Each view's infrared corners as its colour corners number them: a board whose corner order
  // the detector cannot fix (both counts even: a half turn looks alike) may come reversed, so
  // the order nearer to where the starting model puts them is taken, and corners farther than
  // any factory model's error from both orders are left out.
  std::vector<bool> with_ir(used.size(), false);
  std::vector<std::vector<cv::Point2f>> ir_points(used.size());
  for (size_t v = 0; v < used.size(); ++v) {
    const std::vector<cv::Point2f>& found = used[v]->ir_points;
    const std::vector<cv::Point3f>& corners = used[v]->cornerPoints();
    if (found.empty() || found.size() != corners.size()) continue;
    const Eigen::Isometry3d depth_from_board = start.color_from_depth.inverse() * boards[v];
    double straight = 0.0;
    double reversed = 0.0;
    const std::size_t n = found.size();
    for (std::size_t i = 0; i < n; ++i) {
      const cv::Point3f& c = corners[i];
      const Eigen::Vector2d px =
          start.depth.project(depth_from_board * Eigen::Vector3f(c.x, c.y, c.z).cast<double>());
      straight += std::hypot(px.x() - static_cast<double>(found[i].x),
                             px.y() - static_cast<double>(found[i].y));
      reversed += std::hypot(px.x() - static_cast<double>(found[n - 1 - i].x),
                             px.y() - static_cast<double>(found[n - 1 - i].y));
    }
    const double best = std::min(straight, reversed) / static_cast<double>(n);
    if (best > o.max_ir_start_error_px) {
      out.rejected.push_back(
          used[v]->label + ": its infrared corners lie " + f2(best) +
          " px from where the starting model puts them: left out, its depth kept");
      continue;
    }
    ir_points[v] = found;
    if (reversed < straight) std::reverse(ir_points[v].begin(), ir_points[v].end());
    with_ir[v] = true;
  }
  out.ir_views = static_cast<int>(std::count(with_ir.begin(), with_ir.end(), true));
  const bool free_common = o.min_ir_views > 0 && out.ir_views >= o.min_ir_views;

  // The range bias: a Fourier series in depth over the period the options give (none when the
  // boards' depths span less than half of it: one distance says nothing of how the bias changes).
  DepthCorrection correction;
  {
    double lo = 1e9;
    double hi = -1e9;
    for (const auto& view : samples)
      for (const Sample& smp : view) {
        lo = std::min(lo, smp.z);
        hi = std::max(hi, smp.z);
      }
    if (o.correction_period_m > 0.0 && hi - lo >= 0.5 * o.correction_period_m) {
      correction.period_m = o.correction_period_m;
      correction.z_min = lo;
      correction.z_max = hi;
      correction.harmonics_mm.assign(2 * static_cast<std::size_t>(o.correction_harmonics), 0.0);
    } else if (o.correction_period_m <= 0.0) {
      out.correction_note =
          "no depth correction asked for (a structured-light camera has no wiggling)";
    } else {
      out.correction_note =
          "no depth correction: the boards' depths span " + f2(std::max(0.0, hi - lo)) +
          " m, at least " + f2(0.5 * o.correction_period_m) +
          " m (half the wiggling period) needed: hold the board at more distances";
    }
  }
  bool corrected = !correction.empty();
  // The coefficients (mm); without a correction every sample's weights are zero and they stay.
  std::vector<double> control(4, 0.0);
  const auto weightsOf = [&](double z, double w[4]) {
    w[0] = w[1] = w[2] = w[3] = 0.0;
    if (corrected) DepthCorrection::basis(z, correction.period_m, 2 * o.correction_harmonics, w);
  };

  // One solve with the depth offset of one square parity free (the other's is the reference, 0).
  std::array<double, 4> k0 = k;
  std::array<double, 2> d0 = d;
  std::array<double, 4> prism0 = prism;
  Pose6 cfd0 = cfd;
  std::vector<Pose6> boards0 = board_params;
  std::vector<double> control0 = control;
  const auto solve = [&](std::size_t free_parity) {
    k = k0;
    d = d0;
    prism = prism0;
    cfd = cfd0;
    board_params = boards0;
    control = control0;
    offsets = {0.0, 0.0};
    ceres::Problem problem;
    for (size_t v = 0; v < used.size(); ++v) {
      for (size_t i = 0; i < used[v]->object_points.size(); ++i)
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<ColorCornerCost, 2, 6>(new ColorCornerCost(
                used[v]->color_points[i], used[v]->cornerPoints()[i], &color, o.color_sigma_px)),
            nullptr, board_params[v].data());
      if (with_ir[v])
        for (size_t i = 0; i < used[v]->object_points.size(); ++i)
          problem.AddResidualBlock(new ceres::AutoDiffCostFunction<IrCornerCost, 2, 4, 2, 4, 6, 6>(
                                       new IrCornerCost(ir_points[v][i], used[v]->cornerPoints()[i],
                                                        dist[2], dist[3], dist[4], o.ir_sigma_px)),
                                   new ceres::HuberLoss(3.0), k.data(), d.data(), prism.data(),
                                   cfd.data(), board_params[v].data());
      for (const Sample& s : samples[v]) {
        double w[4];
        weightsOf(s.z, w);
        double* c = control.data();
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<DepthPlaneCost, 1, 4, 2, 4, 6, 6, 1, 1, 1, 1, 1>(
                new DepthPlaneCost(s.u, s.v, s.z, dist[2], dist[3], dist[4], o.depth_sigma_m, w)),
            new ceres::HuberLoss(o.huber_sigmas), k.data(), d.data(), prism.data(), cfd.data(),
            board_params[v].data(), &offsets[offsetOf(s)], c, c + 1, c + 2, c + 3);
      }
    }
    for (std::size_t j = 0; j < control.size(); ++j)
      if (problem.HasParameterBlock(&control[j]) &&
          static_cast<int>(j) >= (corrected ? 2 * o.correction_harmonics : 0))
        problem.SetParameterBlockConstant(&control[j]);
    if (!o.estimate_distortion) problem.SetParameterBlockConstant(d.data());
    if (prism_fitted)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PrismPrior, 4, 4>(
                                   new PrismPrior{1.0 / o.thin_prism_sigma}),
                               nullptr, prism.data());
    else
      problem.SetParameterBlockConstant(prism.data());
    for (std::size_t p = 0; p < offsets.size(); ++p) {
      const bool free = p == free_parity ? o.estimate_print_offsets : free_common;
      if (problem.HasParameterBlock(&offsets[p]) && !free)
        problem.SetParameterBlockConstant(&offsets[p]);
    }
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_SCHUR;
    so.max_num_iterations = 100;
    so.num_threads = 2;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (!summary.IsSolutionUsable())
      throw InvalidInput("depth-colour calibration did not converge: " + summary.message);
  };
  const auto modelNow = [&] {
    RgbdIntrinsics m = start;
    m.depth.fx = k[0];
    m.depth.fy = k[1];
    m.depth.cx = k[2];
    m.depth.cy = k[3];
    m.depth.dist = dist;
    m.depth.dist[0] = d[0];
    m.depth.dist[1] = d[1];
    if (m.depth.dist.size() == 12)
      for (std::size_t i = 0; i < 4; ++i) m.depth.dist[8 + i] = prism[i];
    m.color_from_depth = fromParams(cfd);
    return m;
  };
  solve(1);
  // Parity 1 read nearer than parity 0: it is the light one, the reference; solve again so.
  std::size_t dark = 1;
  if (o.estimate_print_offsets && offsets[1] < offsets[0]) solve(dark = 0);
  if (o.estimate_print_offsets) {
    // The squares were told apart with the starting model, a few mm off at a board's far edge:
    // tell them apart again with the fitted one, and fit again from it.
    const RgbdIntrinsics relabel = modelNow();
    for (size_t v = 0; v < used.size(); ++v) {
      std::vector<Sample> again = boardSamples(*used[v], fromParams(board_params[v]), relabel, o);
      if (static_cast<int>(again.size()) >= o.min_samples_per_view) samples[v] = std::move(again);
    }
    k0 = k;
    d0 = d;
    prism0 = prism;
    cfd0 = cfd;
    boards0 = board_params;
    control0 = control;
    solve(dark);
  }
  if (corrected) {
    correction.harmonics_mm.assign(control.begin(), control.begin() + 2 * o.correction_harmonics);
    // A correction of less than noise is none: kept only where the bias it takes out is real.
    if (correction.peakToPeakMm() >= o.min_correction_mm) {
      out.depth_correction = correction;
    } else {
      out.correction_note = "no depth correction: no range bias found (" +
                            f2(correction.peakToPeakMm()) + " mm peak to peak over " +
                            f2(correction.z_min) + "-" + f2(correction.z_max) + " m, below " +
                            f2(o.min_correction_mm) + " mm)";
      correction = DepthCorrection();
      // Fit again without it: the intrinsics must not keep what the dropped terms took.
      corrected = false;
      std::fill(control.begin(), control.end(), 0.0);
      control0 = control;
      solve(dark);
    }
  }

  const RgbdIntrinsics fitted = modelNow();
  out.depth = fitted.depth;
  if (const std::string why = out.depth.invalidReason(); !why.empty())
    throw InvalidInput("depth-colour calibration gave an invalid depth camera: " + why);
  out.color_from_depth = fitted.color_from_depth;
  out.dark_offset_mm =
      o.estimate_print_offsets ? 1000.0 * (offsets[dark] - offsets[1 - dark]) : 0.0;
  out.depth_offset_estimated = free_common;
  out.depth_offset_mm = free_common ? 1000.0 * offsets[1 - dark] : 0.0;

  double ss_depth = 0.0;
  double ss_color = 0.0;
  int n_color = 0;
  double ss_ir = 0.0;
  int n_ir = 0;
  for (size_t v = 0; v < used.size(); ++v) {
    const Eigen::Isometry3d board = fromParams(board_params[v]);
    double ss = 0.0;
    double sum = 0.0;
    for (const Sample& s : samples[v]) {
      const double e = planeDistance(s, out.depth, out.color_from_depth, board,
                                     offsets[offsetOf(s)] + correction.biasAt(s.z));
      ss += e * e;
      sum += e;
    }
    ss_depth += ss;
    out.samples += static_cast<int>(samples[v].size());
    out.used.push_back(used[v]->label);
    out.per_view_depth_rms_mm.push_back(1000.0 * std::sqrt(ss / samples[v].size()));
    out.per_view_depth_bias_mm.push_back(1000.0 * sum / samples[v].size());
    if (with_ir[v]) {
      const Eigen::Isometry3d depth_from_board = out.color_from_depth.inverse() * board;
      for (size_t i = 0; i < used[v]->object_points.size(); ++i) {
        const cv::Point3f& o3 = used[v]->cornerPoints()[i];
        const Eigen::Vector2d px =
            out.depth.project(depth_from_board * Eigen::Vector3f(o3.x, o3.y, o3.z).cast<double>());
        const cv::Point2f& m = ir_points[v][i];
        ss_ir += (px - Eigen::Vector2f(m.x, m.y).cast<double>()).squaredNorm();
        ++n_ir;
      }
    }
    for (size_t i = 0; i < used[v]->object_points.size(); ++i) {
      const cv::Point3f& o3 = used[v]->cornerPoints()[i];
      const Eigen::Vector2d px =
          color.project(board * Eigen::Vector3f(o3.x, o3.y, o3.z).cast<double>());
      const cv::Point2f& m = used[v]->color_points[i];
      ss_color += (px - Eigen::Vector2f(m.x, m.y).cast<double>()).squaredNorm();
      ++n_color;
    }
  }
  out.depth_rms_mm = 1000.0 * std::sqrt(ss_depth / std::max(1, out.samples));

  // The profile against range: each sample's depth against where its ray meets the board.
  {
    const double bin = 0.05;
    std::map<long, std::pair<double, int>> bins;
    for (size_t v = 0; v < used.size(); ++v) {
      const Eigen::Isometry3d board_from_depth =
          fromParams(board_params[v]).inverse() * out.color_from_depth;
      for (const Sample& s : samples[v]) {
        const Eigen::Vector3d ray = board_from_depth.linear() * out.depth.rayThrough({s.u, s.v});
        const Eigen::Vector3d& origin = board_from_depth.translation();
        if (std::abs(ray.z()) < 1e-9) continue;
        const double z_board = -origin.z() / ray.z();  // the ray has z = 1 in the depth frame
        const double measured = s.z - offsets[offsetOf(s)] - z_board;
        auto& b = bins[static_cast<long>(std::floor(s.z / bin))];
        b.first += measured;
        ++b.second;
      }
    }
    for (const auto& [index, b] : bins) {
      const double z = (static_cast<double>(index) + 0.5) * bin;
      out.profile_z_m.push_back(z);
      out.profile_measured_mm.push_back(1000.0 * b.first / b.second);
      out.profile_samples.push_back(b.second);
      out.profile_correction_mm.push_back(1000.0 * correction.biasAt(z));
    }
  }
  out.color_rms_px = std::sqrt(ss_color / std::max(1, n_color));
  out.ir_rms_px = n_ir > 0 ? std::sqrt(ss_ir / n_ir) : 0.0;
  return out;
}

}  // namespace air

#include "calibration/intrinsics_calibration.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <array>
#include <opencv2/calib3d.hpp>

#include "calibration/camera_projection.hpp"
#include "geometry/errors.hpp"

namespace air {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

struct Solve {
  double rms = 0.0;
  cv::Mat k;
  cv::Mat d;
  std::vector<cv::Mat> rvecs;
  std::vector<cv::Mat> tvecs;
  cv::Mat std_intrinsics;
  std::vector<double> per_view;
};

Solve solve(const std::vector<const BoardView*>& views, cv::Size size, const IntrinsicsOptions& o) {
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img;
  for (const BoardView* v : views) {
    obj.push_back(v->object_points);
    img.push_back(v->image_points);
  }
  int flags = 0;
  if (o.fix_aspect_ratio) flags |= cv::CALIB_FIX_ASPECT_RATIO;
  if (o.rational_model) flags |= cv::CALIB_RATIONAL_MODEL;
  Solve s;
  s.k = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat std_extrinsics;
  cv::Mat per_view;
  try {
    s.rms = cv::calibrateCamera(
        obj, img, size, s.k, s.d, s.rvecs, s.tvecs, s.std_intrinsics, std_extrinsics, per_view,
        flags, cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  } catch (const cv::Exception& e) {
    throw InvalidInput("intrinsics: OpenCV's calibration failed on " +
                       std::to_string(views.size()) + " views: " + e.err);
  }
  s.per_view.assign(per_view.begin<double>(), per_view.end<double>());
  // OpenCV's output length follows its flags loosely (the rational model can come back with the
  // thin-prism and tilt slots too): the model's own length, the rest zero.
  const int terms = o.rational_model ? 8 : 5;
  cv::Mat d = cv::Mat::zeros(1, terms, CV_64F);
  const cv::Mat flat = s.d.reshape(1, 1);
  for (int i = 0; i < terms && i < static_cast<int>(flat.total()); ++i)
    d.at<double>(i) = flat.at<double>(i);
  s.d = d;
  return s;
}

// One corner of a board whose face is z(xi, eta) = a xi^2 + b eta^2 + c xi eta + d xi^2 eta^2
// in its own frame, seen by an OpenCV camera (the distortion's 12 coefficients, those the model
// leaves out held at zero).
struct ShapedCornerCost {
  ShapedCornerCost(const cv::Point2f& uv, const cv::Point3f& p, double xi_, double eta_)
      : u(static_cast<double>(uv.x)),
        v(static_cast<double>(uv.y)),
        x(static_cast<double>(p.x)),
        y(static_cast<double>(p.y)),
        xi(xi_),
        eta(eta_) {}
  template <typename T>
  bool operator()(const T* k, const T* d, const T* pose, const T* shape, T* res) const {
    const T z = shape[0] * xi * xi + shape[1] * eta * eta + shape[2] * xi * eta +
                shape[3] * xi * xi * eta * eta;
    const T xb[3] = {T(x), T(y), z};
    T xc[3];
    ceres::AngleAxisRotatePoint(pose, xb, xc);
    for (int i = 0; i < 3; ++i) xc[i] += pose[3 + i];
    T uv[2];
    projectWithDistortionParams(k, d, xc, uv);
    res[0] = uv[0] - u;
    res[1] = uv[1] - v;
    return true;
  }
  double u, v, x, y, xi, eta;
};

struct BoardShape {
  std::array<double, 4> terms{};
  double x0 = 0.0, x1 = 1.0, y0 = 0.0, y1 = 1.0;  // the corner grid's extent
  double xi(double x) const { return (2.0 * x - x0 - x1) / (x1 - x0); }
  double eta(double y) const { return (2.0 * y - y0 - y1) / (y1 - y0); }
  double z(double x, double y) const {
    const double a = xi(x), b = eta(y);
    return terms[0] * a * a + terms[1] * b * b + terms[2] * a * b + terms[3] * a * a * b * b;
  }
};

// Refines a flat solve with the board's shape: intrinsics, distortion, every
// view's pose and the four shape terms in one problem. The RMS and per-view RMS are OpenCV's
// (sqrt of the mean squared corner distance).
void refineWithBoardShape(const std::vector<const BoardView*>& views, Solve& s, BoardShape& shape,
                          const IntrinsicsOptions& o) {
  double x0 = 1e30, x1 = -1e30, y0 = 1e30, y1 = -1e30;
  for (const BoardView* v : views)
    for (const cv::Point3f& p : v->object_points) {
      x0 = std::min(x0, static_cast<double>(p.x));
      x1 = std::max(x1, static_cast<double>(p.x));
      y0 = std::min(y0, static_cast<double>(p.y));
      y1 = std::max(y1, static_cast<double>(p.y));
    }
  if (!(x1 > x0) || !(y1 > y0)) return;
  shape.x0 = x0;
  shape.x1 = x1;
  shape.y0 = y0;
  shape.y1 = y1;
  std::array<double, 4> k = {s.k.at<double>(0, 0), s.k.at<double>(1, 1), s.k.at<double>(0, 2),
                             s.k.at<double>(1, 2)};
  const std::size_t terms = s.d.total();
  std::array<double, kDistortionTerms> d{};
  for (std::size_t i = 0; i < terms && i < d.size(); ++i)
    d[i] = s.d.at<double>(static_cast<int>(i));
  std::vector<std::array<double, 6>> poses(views.size());
  ceres::Problem problem;
  for (std::size_t i = 0; i < views.size(); ++i) {
    for (std::size_t j = 0; j < 3; ++j) {
      poses[i][j] = s.rvecs[i].at<double>(static_cast<int>(j));
      poses[i][j + 3] = s.tvecs[i].at<double>(static_cast<int>(j));
    }
    const BoardView& v = *views[i];
    for (std::size_t c = 0; c < v.image_points.size(); ++c) {
      const cv::Point3f& p = v.object_points[c];
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<ShapedCornerCost, 2, 4, kDistortionTerms, 6, 4>(
              new ShapedCornerCost(v.image_points[c], p, shape.xi(static_cast<double>(p.x)),
                                   shape.eta(static_cast<double>(p.y)))),
          nullptr, k.data(), d.data(), poses[i].data(), shape.terms.data());
    }
  }
  const std::vector<int> unused =
      unusedDistortionTerms(o.thin_prism ? 12 : terms, o.rational_model);
  if (!unused.empty())
    problem.SetManifold(d.data(), new ceres::SubsetManifold(kDistortionTerms, unused));
  if (!o.estimate_board_shape) problem.SetParameterBlockConstant(shape.terms.data());
  if (o.thin_prism && o.thin_prism_sigma > 0.0)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ThinPrismPrior, 4, kDistortionTerms>(
                                 new ThinPrismPrior{std::max(s.rms, 0.01) / o.thin_prism_sigma}),
                             nullptr, d.data());
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_SCHUR;
  so.max_num_iterations = 100;
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) return;
  // The errors per view, as OpenCV reports them.
  std::vector<double> per_view;
  double total = 0.0;
  std::size_t points = 0;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const BoardView& v = *views[i];
    double sum = 0.0;
    for (std::size_t c = 0; c < v.image_points.size(); ++c) {
      const cv::Point3f& p = v.object_points[c];
      const ShapedCornerCost cost(v.image_points[c], p, shape.xi(static_cast<double>(p.x)),
                                  shape.eta(static_cast<double>(p.y)));
      double r[2];
      cost(k.data(), d.data(), poses[i].data(), shape.terms.data(), r);
      sum += r[0] * r[0] + r[1] * r[1];
    }
    per_view.push_back(std::sqrt(sum / static_cast<double>(v.image_points.size())));
    total += sum;
    points += v.image_points.size();
  }
  s.k.at<double>(0, 0) = k[0];
  s.k.at<double>(1, 1) = k[1];
  s.k.at<double>(0, 2) = k[2];
  s.k.at<double>(1, 2) = k[3];
  if (o.thin_prism && terms < 12) {
    const cv::Mat grown = cv::Mat::zeros(1, 12, CV_64F);
    s.d.reshape(1, 1).copyTo(grown.colRange(0, static_cast<int>(terms)));
    s.d = grown;
  }
  for (std::size_t i = 0; i < s.d.total() && i < d.size(); ++i)
    s.d.at<double>(static_cast<int>(i)) = d[i];
  for (std::size_t i = 0; i < views.size(); ++i)
    for (std::size_t j = 0; j < 3; ++j) {
      s.rvecs[i].at<double>(static_cast<int>(j)) = poses[i][j];
      s.tvecs[i].at<double>(static_cast<int>(j)) = poses[i][j + 3];
    }
  s.per_view = per_view;
  s.rms = std::sqrt(total / static_cast<double>(std::max<std::size_t>(points, 1)));
}

// Zhang's method needs boards at two or more orientations: parallel boards (however placed)
// leave the focal length free, and OpenCV then returns a plausible-looking but arbitrary one.
void refuseParallelBoards(const Solve& s, const IntrinsicsOptions& o) {
  std::vector<cv::Vec3d> normals;
  for (const cv::Mat& rv : s.rvecs) {
    cv::Mat r;
    cv::Rodrigues(rv, r);
    normals.emplace_back(r.at<double>(0, 2), r.at<double>(1, 2), r.at<double>(2, 2));
  }
  double spread = 0.0;
  for (size_t i = 0; i < normals.size(); ++i)
    for (size_t j = i + 1; j < normals.size(); ++j)
      spread = std::max(spread, std::acos(std::min(1.0, std::abs(normals[i].dot(normals[j])))));
  spread *= 180.0 / CV_PI;
  if (spread < o.min_orientation_spread_deg) {
    char why[260];
    std::snprintf(why, sizeof(why),
                  "intrinsics: the boards of all %zu views face within %.1f deg of one "
                  "orientation (coplanar or parallel views); tilt the board by at least %.0f deg "
                  "between captures",
                  normals.size(), spread, o.min_orientation_spread_deg);
    throw InvalidInput(why);
  }
}

}  // namespace

IntrinsicsResult calibrateIntrinsics(const std::vector<BoardView>& views, cv::Size image_size,
                                     const IntrinsicsOptions& options,
                                     std::vector<RejectedView> already_rejected) {
  IntrinsicsResult result;
  result.rejected = std::move(already_rejected);
  std::vector<const BoardView*> active;
  for (const BoardView& v : views) {
    if (v.image_points.size() < 6 || v.image_points.size() != v.object_points.size()) {
      result.rejected.push_back({v.name, "too few board corners"});
      continue;
    }
    active.push_back(&v);
  }
  auto refuse_if_too_few = [&]() {
    if (static_cast<int>(active.size()) < options.min_views)
      throw InvalidInput("intrinsics: only " + std::to_string(active.size()) +
                         " usable views, at least " + std::to_string(options.min_views) +
                         " needed (views with a board found: tilt the board between captures)");
  };
  refuse_if_too_few();

  Solve s = solve(active, image_size, options);
  refuseParallelBoards(s, options);
  // Drop the worst outlier at a time and re-solve, so one bad view cannot hide another.
  for (;;) {
    const double med = median(s.per_view);
    const double limit = std::max(options.outlier_factor * med, options.outlier_floor_px);
    size_t worst = 0;
    for (size_t i = 1; i < s.per_view.size(); ++i)
      if (s.per_view[i] > s.per_view[worst]) worst = i;
    if (s.per_view.empty() || s.per_view[worst] <= limit) break;
    char why[160];
    std::snprintf(why, sizeof(why), "outlier: %.2f px RMS, more than %.2f px (%.1f x median)",
                  s.per_view[worst], limit, options.outlier_factor);
    result.rejected.push_back({active[worst]->name, why});
    active.erase(active.begin() + static_cast<long>(worst));
    refuse_if_too_few();
    s = solve(active, image_size, options);
    refuseParallelBoards(s, options);
  }

  BoardShape shape;
  // The thin-prism terms only from views enough to tell them from the principal point and the
  // board's shape (IntrinsicsOptions::thin_prism_min_views).
  IntrinsicsOptions fit = options;
  fit.thin_prism =
      options.thin_prism && static_cast<int>(active.size()) >= options.thin_prism_min_views;
  result.thin_prism = fit.thin_prism;
  if (fit.estimate_board_shape || fit.thin_prism) {
    for (cv::Mat& m : s.rvecs) m = m.clone();  // refined in place
    for (cv::Mat& m : s.tvecs) m = m.clone();
    s.d = s.d.reshape(1, 1).clone();
    refineWithBoardShape(active, s, shape, fit);
  }
  result.thin_prism = fit.thin_prism && s.d.total() >= 12;  // not when the refinement failed
  if (options.estimate_board_shape) {
    result.board_shape.assign(shape.terms.begin(), shape.terms.end());
    result.board_extent[0] = shape.x0;
    result.board_extent[1] = shape.x1;
    result.board_extent[2] = shape.y0;
    result.board_extent[3] = shape.y1;
    // The corners' distances from their best-fit plane: every board point some view saw (a
    // ChArUco view may show part of the board).
    std::vector<Eigen::Vector3d> pts;
    for (const BoardView* v : active)
      for (const cv::Point3f& p : v->object_points) {
        const double x = static_cast<double>(p.x), y = static_cast<double>(p.y);
        const Eigen::Vector3d q(x, y, shape.z(x, y));
        if (std::none_of(pts.begin(), pts.end(), [&](const Eigen::Vector3d& o) { return o == q; }))
          pts.push_back(q);
      }
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& p : pts) centroid += p / static_cast<double>(pts.size());
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const auto& p : pts) scatter += (p - centroid) * (p - centroid).transpose();
    const Eigen::Vector3d normal =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors().col(0);
    double sum2 = 0.0;
    for (const auto& p : pts) {
      const double dist = std::abs((p - centroid).dot(normal));
      result.board_flatness_max = std::max(result.board_flatness_max, dist);
      sum2 += dist * dist;
    }
    result.board_flatness_rms = std::sqrt(sum2 / static_cast<double>(pts.size()));
  }

  PinholeCamera& c = result.camera;
  c.width = image_size.width;
  c.height = image_size.height;
  c.fx = s.k.at<double>(0, 0);
  c.fy = s.k.at<double>(1, 1);
  c.cx = s.k.at<double>(0, 2);
  c.cy = s.k.at<double>(1, 2);
  c.dist.assign(s.d.begin<double>(), s.d.end<double>());
  result.rms = s.rms;
  for (const BoardView* v : active) result.used.push_back(v->name);
  result.per_view_rms = s.per_view;
  result.rvecs = s.rvecs;
  result.tvecs = s.tvecs;
  result.std_intrinsics = s.std_intrinsics;
  const std::string why = c.invalidReason();
  if (!why.empty()) throw InvalidInput("intrinsics: calibration diverged: " + why);
  return result;
}

cv::Point3f IntrinsicsResult::shapedBoardPoint(const cv::Point3f& p) const {
  if (board_shape.size() != 4) return p;
  BoardShape shape;
  for (std::size_t i = 0; i < 4; ++i) shape.terms[i] = board_shape[i];
  shape.x0 = board_extent[0];
  shape.x1 = board_extent[1];
  shape.y0 = board_extent[2];
  shape.y1 = board_extent[3];
  return {p.x, p.y,
          p.z + static_cast<float>(shape.z(static_cast<double>(p.x), static_cast<double>(p.y)))};
}

void saveOpenCvIntrinsics(const std::string& path, const IntrinsicsResult& r,
                          const BoardSpec& board, const IntrinsicsOptions& options) {
  const std::string tmp = path + ".tmp";
  try {
    cv::FileStorage fs(tmp, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) throw FileError(path, "", "cannot be written");
    const std::time_t now = std::time(nullptr);
    char stamp[64];
    std::strftime(stamp, sizeof(stamp), "%Y-%m-%d %H:%M:%S", std::localtime(&now));
    fs << "calibration_time" << stamp;
    fs << "nr_of_frames" << static_cast<int>(r.used.size());
    fs << "image_width" << r.camera.width << "image_height" << r.camera.height;
    fs << "board_width" << board.cols << "board_height" << board.rows;
    fs << "square_size" << board.square;
    int flags = 0;
    if (options.fix_aspect_ratio) flags |= cv::CALIB_FIX_ASPECT_RATIO;
    if (options.rational_model) flags |= cv::CALIB_RATIONAL_MODEL;
    if (r.thin_prism) flags |= cv::CALIB_THIN_PRISM_MODEL;  // fitted (views enough), not asked
    if (options.fix_aspect_ratio) fs << "fix_aspect_ratio" << 1.0;
    fs << "flags" << flags;
    fs << "camera_matrix" << cv::Mat(r.camera.cameraMatrix());
    fs << "distortion_coefficients" << r.camera.distCoeffs();
    fs << "avg_reprojection_error" << r.rms;
    fs << "per_view_reprojection_errors" << cv::Mat(r.per_view_rms, true);
    fs << "views_used"
       << "[";
    for (const auto& n : r.used) fs << n;
    fs << "]";
    fs << "views_rejected"
       << "[";
    for (const auto& v : r.rejected)
      fs << "{"
         << "name" << v.name << "reason" << v.reason << "}";
    fs << "]";
    fs.release();
  } catch (const cv::Exception& e) {
    std::filesystem::remove(tmp);
    throw FileError(path, "", std::string("cannot be written: ") + e.err);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw FileError(path, "", "cannot be replaced: " + ec.message());
}

}  // namespace air

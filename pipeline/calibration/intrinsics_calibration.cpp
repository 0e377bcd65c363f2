#include "calibration/intrinsics_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include <array>
#include <opencv2/calib3d.hpp>

#include "calibration/board_geometry.hpp"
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

// Refines a flat solve with the board's geometry (board_geometry.hpp): intrinsics, distortion,
// every view's pose, the board's shape and (`release`) its corners in one problem. The RMS and
// per-view RMS are OpenCV's (sqrt of the mean squared corner distance).
void refineWithBoard(const std::vector<const BoardView*>& views, Solve& s, BoardGeometry& geometry,
                     const IntrinsicsOptions& o, bool release) {
  std::vector<BoardFitCamera> cams(1);
  BoardFitCamera& c = cams[0];
  c.k = {s.k.at<double>(0, 0), s.k.at<double>(1, 1), s.k.at<double>(0, 2), s.k.at<double>(1, 2)};
  const std::size_t terms = s.d.total();
  for (std::size_t i = 0; i < terms && i < c.d.size(); ++i)
    c.d[i] = s.d.at<double>(static_cast<int>(i));
  c.free = true;
  c.unused_terms = unusedDistortionTerms(o.thin_prism ? 12 : terms, o.rational_model);
  c.thin_prism_sigma = o.thin_prism ? o.thin_prism_sigma : 0.0;
  std::vector<BoardFitView> fv(views.size());
  for (std::size_t i = 0; i < views.size(); ++i) {
    fv[i].image_points = &views[i]->image_points;
    fv[i].object_points = &views[i]->object_points;
    for (std::size_t j = 0; j < 3; ++j) {
      fv[i].pose[j] = s.rvecs[i].at<double>(static_cast<int>(j));
      fv[i].pose[j + 3] = s.tvecs[i].at<double>(static_cast<int>(j));
    }
  }
  BoardFitOptions fo;
  fo.estimate_shape = o.estimate_board_shape;
  fo.release_points = release;
  fo.print_sigma_m = o.print_sigma_m;
  fo.hold_smooth_part = o.hold_smooth_print;
  fo.shape_sigma_m = 0.0;  // seen from everywhere, the shape needs no prior
  const BoardFitResult r = fitBoard(cams, fv, fo);
  if (!r.usable) return;
  geometry = r.geometry;
  s.k.at<double>(0, 0) = c.k[0];
  s.k.at<double>(1, 1) = c.k[1];
  s.k.at<double>(0, 2) = c.k[2];
  s.k.at<double>(1, 2) = c.k[3];
  if (o.thin_prism && terms < 12) {
    const cv::Mat grown = cv::Mat::zeros(1, 12, CV_64F);
    s.d.reshape(1, 1).copyTo(grown.colRange(0, static_cast<int>(terms)));
    s.d = grown;
  }
  for (std::size_t i = 0; i < s.d.total() && i < c.d.size(); ++i)
    s.d.at<double>(static_cast<int>(i)) = c.d[i];
  s.per_view.clear();
  for (std::size_t i = 0; i < views.size(); ++i) {
    for (std::size_t j = 0; j < 3; ++j) {
      s.rvecs[i].at<double>(static_cast<int>(j)) = fv[i].pose[j];
      s.tvecs[i].at<double>(static_cast<int>(j)) = fv[i].pose[j + 3];
    }
    s.per_view.push_back(fv[i].rms_px);
  }
  s.rms = r.rms_px;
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

  // The thin-prism terms and the released print only from views enough to tell them from the
  // principal point and the board's shape (IntrinsicsOptions::thin_prism_min_views,
  // release_min_views).
  IntrinsicsOptions fit = options;
  fit.thin_prism =
      options.thin_prism && static_cast<int>(active.size()) >= options.thin_prism_min_views;
  const bool release =
      options.release_points && static_cast<int>(active.size()) >= options.release_min_views;
  result.rms_nominal = s.rms;
  BoardGeometry geometry;
  if (fit.estimate_board_shape || fit.thin_prism || release) {
    for (cv::Mat& m : s.rvecs) m = m.clone();  // refined in place
    for (cv::Mat& m : s.tvecs) m = m.clone();
    s.d = s.d.reshape(1, 1).clone();
    refineWithBoard(active, s, geometry, fit, release);
  }
  result.thin_prism = fit.thin_prism && s.d.total() >= 12;  // not when the refinement failed
  if (!geometry.empty()) result.board = geometry;
  if (!geometry.empty() && options.estimate_board_shape) {
    result.board_shape.assign(geometry.shape.terms.begin(), geometry.shape.terms.end());
    result.board_extent[0] = geometry.shape.x0;
    result.board_extent[1] = geometry.shape.x1;
    result.board_extent[2] = geometry.shape.y0;
    result.board_extent[3] = geometry.shape.y1;
    result.board_flatness_max = geometry.flatnessMax();
    result.board_flatness_rms = geometry.flatnessRms();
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
  return board.point(p);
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
    // OpenCV's own figure, on the nominal board, and the board as estimated (its corners where
    // the print and the bow put them, board frame, metres: reusable as object points).
    fs << "avg_reprojection_error_nominal_board" << r.rms_nominal;
    if (!r.board.empty()) {
      fs << "board_flatness_max" << r.board.flatnessMax();
      fs << "board_print_rms" << r.board.printRms();
      cv::Mat pts(static_cast<int>(r.board.nominal.size()), 3, CV_64F);
      for (std::size_t i = 0; i < r.board.nominal.size(); ++i) {
        const cv::Point3f p = r.board.point(r.board.nominal[i]);
        pts.at<double>(static_cast<int>(i), 0) = static_cast<double>(p.x);
        pts.at<double>(static_cast<int>(i), 1) = static_cast<double>(p.y);
        pts.at<double>(static_cast<int>(i), 2) = static_cast<double>(p.z);
      }
      fs << "board_points" << pts;
    }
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

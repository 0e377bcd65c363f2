#include "calibration/intrinsics_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <opencv2/calib3d.hpp>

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
  return s;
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

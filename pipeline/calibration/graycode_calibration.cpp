#include "calibration/graycode_calibration.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/calib3d.hpp>
#include <optional>

#include "geometry/errors.hpp"

namespace air {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string sizeText(cv::Size s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

PinholeCamera cameraFrom(const cv::Mat& k, const cv::Mat& d, cv::Size size) {
  PinholeCamera c;
  c.width = size.width;
  c.height = size.height;
  c.fx = k.at<double>(0, 0);
  c.fy = k.at<double>(1, 1);
  c.cx = k.at<double>(0, 2);
  c.cy = k.at<double>(1, 2);
  cv::Mat d64;
  d.convertTo(d64, CV_64F);
  c.dist.assign(d64.begin<double>(), d64.end<double>());
  return c;
}

/// "a: why; b: why" for the reports that were not used.
std::string reasons(const std::vector<GrayCodePoseReport>& reports) {
  std::string out;
  for (const GrayCodePoseReport& r : reports) {
    if (r.used || r.reason.empty()) continue;
    if (!out.empty()) out += "; ";
    out += r.name + ": " + r.reason;
  }
  return out;
}

/// Reprojection RMS of the board in one view with fixed intrinsics (solvePnP), pixels.
double fixedCameraViewRms(const std::vector<cv::Point3f>& obj, const std::vector<cv::Point2f>& img,
                          const PinholeCamera& cam, double* sum_sq) {
  cv::Mat rvec;
  cv::Mat tvec;
  const cv::Mat k(cam.cameraMatrix());
  const cv::Mat d = cam.distCoeffs();
  cv::solvePnP(obj, img, k, d, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
  std::vector<cv::Point2f> back;
  cv::projectPoints(obj, rvec, tvec, k, d, back);
  double s = 0.0;
  for (size_t i = 0; i < img.size(); ++i) {
    const cv::Point2f e = back[i] - img[i];
    s += static_cast<double>(e.dot(e));
  }
  *sum_sq += s;
  return std::sqrt(s / static_cast<double>(img.size()));
}

}  // namespace

std::string GrayCodeCalibrationOptions::invalidReason() const {
  if (board.kind != BoardSpec::Kind::Chessboard) return "board must be a chessboard";
  if (board.cols < 2 || board.rows < 2) return "board must have at least 2x2 inner corners";
  if (!(board.square > 0.0)) return "board square must be positive";
  if (projector.width < 2 || projector.height < 2) return "projector size must be positive";
  if (min_poses < 3) return "min_poses must be at least 3";
  if (min_corners_per_pose < 6) return "min_corners_per_pose must be at least 6";
  if (camera) {
    const std::string why = camera->invalidReason();
    if (!why.empty()) return "camera: " + why;
  }
  return decode.invalidReason();
}

GrayCodeCalibrator::GrayCodeCalibrator(GrayCodeCalibrationOptions options)
    : options_(std::move(options)), decoder_(options_.projector, options_.decode) {
  const std::string why = options_.invalidReason();
  if (!why.empty()) throw InvalidInput("Gray-code calibration options: " + why);
}

const GrayCodePoseReport& GrayCodeCalibrator::addPose(const GrayCodePose& pose) {
  const Clock::time_point t0 = Clock::now();
  if (!pose.images.empty()) checkCameraSize(pose.name, pose.images.front().size());
  GrayCodePoseCorners c = decoder_.projectorCorners(pose, options_.board);  // checks the count
  const cv::Size size = pose.images.front().size();
  seconds_ += secondsSince(t0);
  return addCorners(std::move(c), size);
}

void GrayCodeCalibrator::checkCameraSize(const std::string& name, cv::Size size) const {
  const cv::Size expected =
      options_.camera ? options_.camera->size() : (corners_.empty() ? size : camera_size_);
  if (size != expected)
    throw InvalidInput("Gray-code pose " + name + ": camera images are " + sizeText(size) + ", " +
                       (options_.camera ? "the given camera's are " : "earlier poses' are ") +
                       sizeText(expected));
}

const GrayCodePoseReport& GrayCodeCalibrator::addCorners(GrayCodePoseCorners c,
                                                         cv::Size camera_size) {
  const Clock::time_point t0 = Clock::now();
  checkCameraSize(c.name, camera_size);
  camera_size_ = camera_size;
  GrayCodePoseReport r;
  r.name = c.name;
  r.corners_found = static_cast<int>(c.board.corners.size());
  r.corners_used = static_cast<int>(c.ids.size());
  r.corners_rejected = c.corners_rejected;
  r.rejection = c.rejection;
  r.decoded_fraction = c.decoded_fraction;
  r.contrast = c.contrast;
  r.reason = c.reason;
  if (r.reason.empty() && r.corners_used < options_.min_corners_per_pose)
    r.reason = "only " + std::to_string(r.corners_used) + " corners mapped into the projector, " +
               std::to_string(options_.min_corners_per_pose) + " needed (" + c.rejection + ")";
  r.used = r.reason.empty();
  corners_.push_back(std::move(c));
  reports_.push_back(std::move(r));
  seconds_ += secondsSince(t0);
  return reports_.back();
}

GrayCodeCalibration GrayCodeCalibrator::calibrate() const {
  const Clock::time_point t0 = Clock::now();
  GrayCodeCalibration out;
  out.poses = reports_;
  const std::vector<cv::Point3f> board_points = options_.board.objectPoints();
  const std::string board_text =
      std::to_string(options_.board.cols) + "x" + std::to_string(options_.board.rows);

  std::vector<size_t> found;   // board found: camera intrinsics
  std::vector<size_t> usable;  // decoded too: projector and stereo
  for (size_t i = 0; i < corners_.size(); ++i) {
    if (corners_[i].board.found) found.push_back(i);
    if (out.poses[i].used) usable.push_back(i);
  }
  const std::string n_poses = std::to_string(corners_.size());
  if (found.empty())
    throw InvalidInput("Gray-code calibration: the " + board_text +
                       " chessboard was never found, in none of the " + n_poses +
                       " poses' white images (check the board size and that it is lit and in "
                       "view)" +
                       (corners_.empty() ? "" : ": " + reasons(out.poses)));
  if (usable.empty()) {
    bool none_decoded = true;
    for (size_t i : found)
      none_decoded = none_decoded && out.poses[i].reason.rfind("patterns not decoded", 0) == 0;
    if (none_decoded)
      throw InvalidInput("Gray-code calibration: the patterns were not decoded in any of the " +
                         std::to_string(found.size()) +
                         " poses where the board was found (is the projector on, and aimed at "
                         "the board?): " +
                         reasons(out.poses));
  }
  auto refuse_if_too_few = [&]() {
    if (static_cast<int>(usable.size()) < options_.min_poses)
      throw InvalidInput("Gray-code calibration: only " + std::to_string(usable.size()) + " of " +
                         n_poses + " board poses usable, at least " +
                         std::to_string(options_.min_poses) +
                         " needed (capture more poses, tilting the board between them)" +
                         (usable.size() < corners_.size() ? ": " + reasons(out.poses) : ""));
  };
  refuse_if_too_few();

  // Camera: calibrated from every pose whose board was found, or given.
  std::map<std::string, double> camera_view_rms;
  // The camera's own calibration from these poses, with the board's estimated shape (none when
  // the camera is given).
  IntrinsicsResult camera_fit;
  // The board as estimated (board_geometry.hpp): by the given camera from the poses' corners,
  // or with the camera's own fit (its shape; its print too from views enough).
  BoardGeometry board_geometry;
  if (options_.camera) {
    out.camera = *options_.camera;
    out.camera_fixed = true;
    double sum_sq = 0.0;
    size_t n = 0;
    std::vector<std::vector<cv::Point3f>> found_obj;
    for (size_t i : found) {
      std::vector<cv::Point3f> obj;
      for (int id : corners_[i].board.ids) obj.push_back(board_points[static_cast<size_t>(id)]);
      out.poses[i].camera_rms =
          fixedCameraViewRms(obj, corners_[i].board.corners, out.camera, &sum_sq);
      n += obj.size();
      found_obj.push_back(std::move(obj));
    }
    out.camera_rms = std::sqrt(sum_sq / static_cast<double>(n));
    std::vector<CameraBoardView> seen;
    for (size_t k = 0; k < found.size(); ++k)
      seen.push_back({&out.camera, &corners_[found[k]].board.corners, &found_obj[k]});
    board_geometry = estimateBoardGeometry(seen, options_.board_fit);
  } else {
    std::vector<BoardView> views;
    for (size_t i : found) {
      BoardView v;
      v.name = corners_[i].name;
      v.image_points = corners_[i].board.corners;
      for (int id : corners_[i].board.ids)
        v.object_points.push_back(board_points[static_cast<size_t>(id)]);
      views.push_back(std::move(v));
    }
    IntrinsicsResult& cam = camera_fit;
    try {
      cam = calibrateIntrinsics(views, camera_size_, options_.camera_intrinsics);
    } catch (const InvalidInput& e) {
      throw InvalidInput(std::string("Gray-code calibration: the camera from the board poses: ") +
                         e.what());
    }
    out.camera = cam.camera;
    out.camera_rms = cam.rms;
    board_geometry = cam.board;
    for (size_t k = 0; k < cam.used.size(); ++k) camera_view_rms[cam.used[k]] = cam.per_view_rms[k];
    for (size_t i : found) {
      auto it = camera_view_rms.find(corners_[i].name);
      if (it != camera_view_rms.end()) out.poses[i].camera_rms = it->second;
    }
    // A pose the camera calibration dropped as an outlier is not trusted for the projector.
    for (const RejectedView& rv : cam.rejected)
      for (size_t k = 0; k < usable.size(); ++k)
        if (corners_[usable[k]].name == rv.name) {
          out.poses[usable[k]].used = false;
          out.poses[usable[k]].reason = "camera calibration: " + rv.reason;
          usable.erase(usable.begin() + static_cast<long>(k));
          break;
        }
    refuse_if_too_few();
  }

  refuseParallelPoses(usable, out.camera);

  // Projector: the same board points against their decoded projector coordinates.
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> proj;
  std::vector<std::vector<cv::Point2f>> cam;
  for (size_t i : usable) {
    const GrayCodePoseCorners& c = corners_[i];
    std::vector<cv::Point3f> o;
    for (int id : c.ids) o.push_back(board_points[static_cast<size_t>(id)]);
    obj.push_back(std::move(o));
    proj.push_back(c.projector);
    cam.push_back(c.camera);
  }
  int flags = 0;
  if (options_.projector_fix_k3) flags |= cv::CALIB_FIX_K3;
  if (options_.projector_zero_tangent) flags |= cv::CALIB_ZERO_TANGENT_DIST;
  if (options_.projector_thin_prism) flags |= cv::CALIB_THIN_PRISM_MODEL;
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-12);
  cv::Mat kp = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat dp;
  std::vector<cv::Mat> rvecs;
  std::vector<cv::Mat> tvecs;
  cv::Mat std_in;
  cv::Mat std_ex;
  cv::Mat per_view;
  out.projector_rms = cv::calibrateCamera(obj, proj, options_.projector, kp, dp, rvecs, tvecs,
                                          std_in, std_ex, per_view, flags, criteria);
  // A bowed or inexactly printed board (as estimated above): the projector and the stereo pair see
  // the board's points where they really are. OpenCV needs an intrinsic guess for points off a
  // plane: the flat solution's.
  if (!board_geometry.empty()) {
    for (auto& o : obj)
      for (cv::Point3f& p : o) p = board_geometry.point(p);
    out.projector_rms =
        cv::calibrateCamera(obj, proj, options_.projector, kp, dp, rvecs, tvecs, std_in, std_ex,
                            per_view, flags | cv::CALIB_USE_INTRINSIC_GUESS, criteria);
  }
  for (size_t k = 0; k < usable.size(); ++k)
    out.poses[usable[k]].projector_rms = per_view.at<double>(static_cast<int>(k));
  out.projector = cameraFrom(kp, dp, options_.projector);
  {
    const std::string why = out.projector.invalidReason();
    if (!why.empty())
      throw InvalidInput("Gray-code calibration: projector calibration diverged: " + why);
  }

  // Stereo: the projector is the first "camera", so R, T map projector into camera.
  cv::Mat kc(out.camera.cameraMatrix());
  kc = kc.clone();
  cv::Mat dc = out.camera.distCoeffs();
  const bool refine = options_.refine_intrinsics_in_stereo && !out.camera_fixed;
  int stereo_flags = refine ? cv::CALIB_USE_INTRINSIC_GUESS : cv::CALIB_FIX_INTRINSIC;
  if (refine) stereo_flags |= flags;
  cv::Mat r;
  cv::Mat t;
  cv::Mat e;
  cv::Mat f;
  out.stereo_rms = cv::stereoCalibrate(obj, proj, cam, kp, dp, kc, dc, options_.projector, r, t, e,
                                       f, stereo_flags, criteria);
  if (refine) {
    out.projector = cameraFrom(kp, dp, options_.projector);
    out.camera = cameraFrom(kc, dc, camera_size_);
  }
  Eigen::Matrix3d rot;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) rot(i, j) = r.at<double>(i, j);
  out.camera_from_projector.linear() = rot;
  out.camera_from_projector.translation() =
      Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2));
  if (!std::isfinite(out.stereo_rms) || !out.camera_from_projector.matrix().allFinite())
    throw InvalidInput("Gray-code calibration: the stereo calibration diverged");
  out.seconds = seconds_ + secondsSince(t0);
  return out;
}

void GrayCodeCalibrator::refuseParallelPoses(const std::vector<size_t>& usable,
                                             const PinholeCamera& camera) const {
  const std::vector<cv::Point3f> board_points = options_.board.objectPoints();
  std::vector<Eigen::Vector3d> normals;
  for (size_t i : usable) {
    const GrayCodePoseCorners& c = corners_[i];
    std::vector<cv::Point3f> obj;
    for (int id : c.ids) obj.push_back(board_points[static_cast<size_t>(id)]);
    if (const auto pose = cameraFromBoard(obj, c.camera, camera))
      normals.emplace_back(pose->linear().col(2));
  }
  double spread = 0.0;
  for (size_t i = 0; i < normals.size(); ++i)
    for (size_t j = i + 1; j < normals.size(); ++j)
      spread = std::max(spread, std::acos(std::min(1.0, std::abs(normals[i].dot(normals[j])))));
  spread *= 180.0 / CV_PI;
  const double need = options_.camera_intrinsics.min_orientation_spread_deg;
  if (spread < need) {
    char why[300];
    std::snprintf(why, sizeof(why),
                  "Gray-code calibration: only coplanar projector views: the board faces within "
                  "%.1f deg of one orientation in all %zu usable poses, so the projector's focal "
                  "length is undetermined; tilt the board by at least %.0f deg between poses",
                  spread, usable.size(), need);
    throw InvalidInput(why);
  }
}

GrayCodeCalibration calibrateGrayCode(const std::vector<GrayCodePose>& poses,
                                      const GrayCodeCalibrationOptions& options) {
  GrayCodeCalibrator calibrator(options);
  for (const GrayCodePose& p : poses) calibrator.addPose(p);
  return calibrator.calibrate();
}

GrayCodeCalibration calibrateGrayCodeCapture(const std::string& dir,
                                             const GrayCodeCalibrationOptions& options) {
  const Clock::time_point t0 = Clock::now();
  GrayCodeCalibration result =
      calibrateGrayCodeCapture(scanGrayCodeCapture(dir, options.projector), options);
  result.seconds = secondsSince(t0);  // scanning and reading the images are part of the job
  return result;
}

GrayCodeCalibration calibrateGrayCodeCapture(const GrayCodeCaptureFolder& capture,
                                             const GrayCodeCalibrationOptions& options) {
  const Clock::time_point t0 = Clock::now();
  GrayCodeCalibrator calibrator(options);
  // Every core reads images while this thread finds each pose's board in its white image and
  // decodes the corner windows' bits as the patterns arrive, each image dropped once read
  // (a few dozen ahead: the board search's time, ~0.1 s, at ~10 ms an image per core).
  const GrayCodeDecoder& decoder = calibrator.decoder();
  const GrayCodeLayout& layout = decoder.layout();
  cv::Mat white;
  GrayCodeWindows windows;
  std::optional<GrayCodeBits> bits;
  forEachGrayCodeImage(capture, 0, 24, [&](std::size_t k, int index, const cv::Mat& image) {
    const std::string& name = capture.poses[k].name;
    if (index == layout.white_index) {
      white = image;
      return true;
    }
    if (index == layout.black_index) {
      windows = decoder.windows(name, white, image, options.board);
      white.release();
      if (!windows.corners.reason.empty()) {
        calibrator.addCorners(std::move(windows.corners), image.size());
        windows = {};
        return false;  // its patterns are not read
      }
      bits.emplace(decoder, windows);
      return true;
    }
    bits->add(index, image);
    if (index == layout.pattern_images - 1) {
      const cv::Size size = image.size();
      calibrator.addCorners(decoder.cornersFromDecoded(std::move(windows), bits->decoded()), size);
      windows = {};
      bits.reset();
    }
    return true;
  });
  GrayCodeCalibration result = calibrator.calibrate();
  result.seconds = secondsSince(t0);  // reading the images is part of the job here
  return result;
}

}  // namespace air

#include "calibration/graycode_result.hpp"

#include <cmath>
#include <filesystem>
#include <opencv2/core/persistence.hpp>

#include "geometry/errors.hpp"

namespace air {

namespace {

GrayCodeSummary::Lens lensOf(const PinholeCamera& c) {
  GrayCodeSummary::Lens l;
  l.fx = c.fx;
  l.fy = c.fy;
  l.cx = c.cx;
  l.cy = c.cy;
  l.dist = c.dist;
  return l;
}

void writeLens(cv::FileStorage& fs, const char* key, const PinholeCamera& c, double rms) {
  fs << key << "{";
  fs << "camera_matrix" << cv::Mat(c.cameraMatrix());
  fs << "distortion_coefficients" << c.distCoeffs();
  fs << "image_width" << c.width << "image_height" << c.height;
  fs << "rms" << rms;
  fs << "}";
}

cv::FileNode require(const cv::FileNode& parent, const std::string& key, const std::string& path,
                     const std::string& prefix) {
  const cv::FileNode n = parent[key];
  if (n.empty()) throw FileError(path, prefix + key, "is missing");
  return n;
}

cv::Mat readMat(const cv::FileNode& parent, const std::string& key, int rows, int cols,
                const std::string& path, const std::string& prefix) {
  cv::Mat m;
  require(parent, key, path, prefix) >> m;
  if (m.empty() || (rows > 0 && m.rows != rows) || (cols > 0 && m.cols != cols))
    throw FileError(path, prefix + key,
                    "must be a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix");
  m.convertTo(m, CV_64F);
  for (auto it = m.begin<double>(); it != m.end<double>(); ++it)
    if (!std::isfinite(*it)) throw FileError(path, prefix + key, "must be finite");
  return m;
}

PinholeCamera readLens(const cv::FileNode& root, const std::string& key, const std::string& path,
                       double* rms) {
  const cv::FileNode n = require(root, key, path, "");
  const std::string prefix = key + ".";
  const cv::Mat k = readMat(n, "camera_matrix", 3, 3, path, prefix);
  cv::Mat d;
  require(n, "distortion_coefficients", path, prefix) >> d;
  PinholeCamera c;
  c.fx = k.at<double>(0, 0);
  c.fy = k.at<double>(1, 1);
  c.cx = k.at<double>(0, 2);
  c.cy = k.at<double>(1, 2);
  d.convertTo(d, CV_64F);
  c.dist.assign(d.begin<double>(), d.end<double>());
  c.width = static_cast<int>(require(n, "image_width", path, prefix));
  c.height = static_cast<int>(require(n, "image_height", path, prefix));
  *rms = static_cast<double>(require(n, "rms", path, prefix));
  const std::string why = c.invalidReason();
  if (!why.empty()) throw FileError(path, key, why);
  return c;
}

}  // namespace

GrayCodeSummary summarizeGrayCodeCalibration(const GrayCodeCalibration& r) {
  GrayCodeSummary s;
  s.camera = lensOf(r.camera);
  s.projector = lensOf(r.projector);
  const Eigen::Matrix3d rot = r.camera_from_projector.linear();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      s.camera_from_projector.R[static_cast<size_t>(3 * i + j)] = rot(i, j);
    s.camera_from_projector.t[static_cast<size_t>(i)] = r.camera_from_projector.translation()(i);
  }
  s.rms.camera = r.camera_rms;
  s.rms.projector = r.projector_rms;
  s.rms.stereo = r.stereo_rms;
  s.seconds = r.seconds;
  return s;
}

void saveGrayCodeCalibration(const std::string& path, const GrayCodeCalibration& r) {
  const std::string tmp = path + ".tmp";
  try {
    cv::FileStorage fs(tmp, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) throw FileError(path, "", "cannot be written");
    fs.writeComment("Gray-code projector-camera calibration (Moreno & Taubin).");
    writeLens(fs, "camera", r.camera, r.camera_rms);
    writeLens(fs, "projector", r.projector, r.projector_rms);
    fs.writeComment("R, T: camera_from_projector, p_camera = R * p_projector + T (board units)");
    const Eigen::Matrix3d rot = r.camera_from_projector.linear();
    const Eigen::Vector3d t = r.camera_from_projector.translation();
    cv::Mat rm(3, 3, CV_64F);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) rm.at<double>(i, j) = rot(i, j);
    fs << "R" << rm;
    fs << "T" << cv::Mat((cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z()));
    fs << "rms" << r.stereo_rms;
    fs << "camera_fixed" << static_cast<int>(r.camera_fixed);
    fs << "seconds" << r.seconds;
    fs << "poses"
       << "[";
    for (const GrayCodePoseReport& p : r.poses) {
      fs << "{";
      fs << "name" << p.name << "used" << static_cast<int>(p.used) << "reason" << p.reason;
      fs << "corners_found" << p.corners_found << "corners_used" << p.corners_used;
      fs << "corners_rejected" << p.corners_rejected << "rejection" << p.rejection;
      fs << "decoded_fraction" << p.decoded_fraction << "contrast" << p.contrast;
      fs << "camera_rms" << p.camera_rms << "projector_rms" << p.projector_rms;
      fs << "}";
    }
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

GrayCodeCalibration loadGrayCodeCalibration(const std::string& path) {
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) throw FileError(path, "", "cannot be read");
  } catch (const cv::Exception& e) {
    throw FileError(path, "", std::string("is not FileStorage YAML: ") + e.err);
  }
  const cv::FileNode root = fs.root();
  GrayCodeCalibration r;
  r.camera = readLens(root, "camera", path, &r.camera_rms);
  r.projector = readLens(root, "projector", path, &r.projector_rms);
  const cv::Mat rm = readMat(root, "R", 3, 3, path, "");
  const cv::Mat t = readMat(root, "T", 3, 1, path, "");
  Eigen::Matrix3d rot;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) rot(i, j) = rm.at<double>(i, j);
  if (!(rot.transpose() * rot).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || rot.determinant() < 0)
    throw FileError(path, "R", "must be a rotation matrix");
  r.camera_from_projector.linear() = rot;
  r.camera_from_projector.translation() =
      Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2));
  r.stereo_rms = static_cast<double>(require(root, "rms", path, ""));
  if (!root["camera_fixed"].empty()) r.camera_fixed = static_cast<int>(root["camera_fixed"]) != 0;
  if (!root["seconds"].empty()) r.seconds = static_cast<double>(root["seconds"]);
  for (const cv::FileNode& n : root["poses"]) {
    GrayCodePoseReport p;
    p.name = static_cast<std::string>(n["name"]);
    p.used = static_cast<int>(n["used"]) != 0;
    p.reason = static_cast<std::string>(n["reason"]);
    p.corners_found = static_cast<int>(n["corners_found"]);
    p.corners_used = static_cast<int>(n["corners_used"]);
    p.corners_rejected = static_cast<int>(n["corners_rejected"]);
    p.rejection = static_cast<std::string>(n["rejection"]);
    p.decoded_fraction = static_cast<double>(n["decoded_fraction"]);
    p.contrast = static_cast<double>(n["contrast"]);
    p.camera_rms = static_cast<double>(n["camera_rms"]);
    p.projector_rms = static_cast<double>(n["projector_rms"]);
    r.poses.push_back(p);
  }
  return r;
}

}  // namespace air

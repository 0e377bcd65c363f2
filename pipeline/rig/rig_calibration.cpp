#include "rig/rig_calibration.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/core/persistence.hpp>
#include <system_error>

#include "geometry/errors.hpp"
#include "geometry/pose.hpp"

namespace air {

namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------- writing

void writeCamera(cv::FileStorage& fs, const std::string& key, const PinholeCamera& c) {
  fs << key << "{";
  fs << "image_width" << c.width << "image_height" << c.height;
  fs << "camera_matrix" << cv::Mat(c.cameraMatrix());
  // OpenCV's tools expect a distortion vector; an ideal lens is written as five zeros.
  fs << "distortion_coefficients"
     << (c.dist.empty() ? cv::Mat::zeros(1, 5, CV_64F) : c.distCoeffs());
  fs << "}";
}

void writeVector(cv::FileStorage& fs, const std::string& key, const Eigen::Vector3d& v) {
  fs << key << cv::Mat(cv::Vec3d(v.x(), v.y(), v.z()));
}

void writePose(cv::FileStorage& fs, const std::string& key, const Eigen::Isometry3d& t) {
  fs << key << cv::Mat(toCv(t));
}

void writeAxis(cv::FileStorage& fs, const std::string& key, const MotorAxis& a) {
  fs << key << "{";
  writeVector(fs, "direction", a.direction);
  writeVector(fs, "point_m", a.point);
  fs << "gain" << a.gain << "offset_rad" << a.offset;
  fs << "hysteresis_rad" << a.hysteresis << "lag_s" << a.lag_s;
  if (a.shortfall != 0.0) fs << "shortfall_rad" << a.shortfall;
  if (a.wobble != 0.0) fs << "wobble_rad" << a.wobble << "wobble_phase_rad" << a.wobble_phase;
  fs << "}";
}

void writeRgbd(cv::FileStorage& fs, const std::string& key, const RgbdIntrinsics& r) {
  fs << key << "{";
  writeCamera(fs, "depth", r.depth);
  writeCamera(fs, "color", r.color);
  writePose(fs, "color_from_depth", r.color_from_depth);
  if (!r.depth_correction.empty()) {
    // The depth camera's range bias (geometry/depth_correction.hpp): a Fourier series in depth.
    fs << "depth_correction"
       << "{";
    fs << "period_m" << r.depth_correction.period_m;
    fs << "harmonics_mm" << cv::Mat(r.depth_correction.harmonics_mm, true).reshape(1, 1);
    fs << "z_min_m" << r.depth_correction.z_min << "z_max_m" << r.depth_correction.z_max;
    fs << "}";
  }
  fs << "}";
}

// ---------------------------------------------------------------- reading

struct Reader {
  std::string path;

  [[noreturn]] void fail(const std::string& field, const std::string& reason) const {
    throw FileError(path, field, reason);
  }

  cv::FileNode need(const cv::FileNode& parent, const std::string& key,
                    const std::string& field) const {
    cv::FileNode n = parent[key];
    if (n.empty()) fail(field, "missing");
    return n;
  }

  double number(const cv::FileNode& parent, const std::string& key,
                const std::string& prefix) const {
    const std::string field = prefix + key;
    const cv::FileNode n = need(parent, key, field);
    if (!n.isReal() && !n.isInt()) fail(field, "must be a number");
    const double v = static_cast<double>(n);
    if (!std::isfinite(v)) fail(field, "must be finite");
    return v;
  }

  int integer(const cv::FileNode& parent, const std::string& key, const std::string& prefix) const {
    const std::string field = prefix + key;
    const cv::FileNode n = need(parent, key, field);
    if (!n.isInt()) fail(field, "must be an integer");
    return static_cast<int>(n);
  }

  cv::Mat matrix(const cv::FileNode& parent, const std::string& key, const std::string& prefix,
                 int rows, int cols) const {
    const std::string field = prefix + key;
    const cv::FileNode n = need(parent, key, field);
    cv::Mat m;
    try {
      n >> m;
    } catch (const cv::Exception&) {
      fail(field, "must be an opencv-matrix");
    }
    if (m.empty()) fail(field, "must be an opencv-matrix");
    m.convertTo(m, CV_64F);
    if (rows > 0 && (m.rows != rows || m.cols != cols) &&
        !(m.total() == static_cast<size_t>(rows) * static_cast<size_t>(cols) && cols == 1))
      fail(field, "must be " + std::to_string(rows) + "x" + std::to_string(cols) + ", is " +
                      std::to_string(m.rows) + "x" + std::to_string(m.cols));
    for (auto it = m.begin<double>(); it != m.end<double>(); ++it)
      if (!std::isfinite(*it)) fail(field, "must be finite");
    return m;
  }

  Eigen::Vector3d vector3(const cv::FileNode& parent, const std::string& key,
                          const std::string& prefix) const {
    const cv::Mat m = matrix(parent, key, prefix, 3, 1);
    return {m.at<double>(0), m.at<double>(1), m.at<double>(2)};
  }

  Eigen::Isometry3d pose(const cv::FileNode& parent, const std::string& key,
                         const std::string& prefix) const {
    const cv::Mat m = matrix(parent, key, prefix, 4, 4);
    Eigen::Matrix4d e;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) e(r, c) = m.at<double>(r, c);
    const Eigen::Matrix3d rot = e.topLeftCorner<3, 3>();
    if ((rot.transpose() * rot - Eigen::Matrix3d::Identity()).norm() > 1e-5 ||
        rot.determinant() < 0.0)
      fail(prefix + key, "rotation part is not a rotation matrix");
    if ((e.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
      fail(prefix + key, "last row must be 0 0 0 1");
    Eigen::Isometry3d t;
    t.matrix() = e;
    return orthonormalized(t);
  }

  PinholeCamera camera(const cv::FileNode& parent, const std::string& key,
                       const std::string& prefix) const {
    const std::string p = prefix + key + ".";
    const cv::FileNode n = need(parent, key, prefix + key);
    PinholeCamera c;
    c.width = integer(n, "image_width", p);
    c.height = integer(n, "image_height", p);
    const cv::Mat k = matrix(n, "camera_matrix", p, 3, 3);
    c.fx = k.at<double>(0, 0);
    c.fy = k.at<double>(1, 1);
    c.cx = k.at<double>(0, 2);
    c.cy = k.at<double>(1, 2);
    const cv::FileNode d = n["distortion_coefficients"];
    if (!d.empty()) {
      const cv::Mat dm = matrix(n, "distortion_coefficients", p, 0, 0);
      c.dist.assign(dm.begin<double>(), dm.end<double>());
    }
    const std::string why = c.invalidReason();
    if (!why.empty()) fail(prefix + key, why);
    return c;
  }

  MotorAxis axis(const cv::FileNode& parent, const std::string& key,
                 const std::string& prefix) const {
    const std::string p = prefix + key + ".";
    const cv::FileNode n = need(parent, key, prefix + key);
    MotorAxis a;
    a.direction = vector3(n, "direction", p);
    a.point = vector3(n, "point_m", p);
    a.gain = number(n, "gain", p);
    a.offset = number(n, "offset_rad", p);
    // Optional: rig.yaml files written before the servo model have neither (no hysteresis, no
    // lag).
    if (!n["hysteresis_rad"].empty()) a.hysteresis = number(n, "hysteresis_rad", p);
    if (!n["lag_s"].empty()) a.lag_s = number(n, "lag_s", p);
    // Optional: the dead band's share, measured by the servo-lag step (none: all backlash).
    if (!n["shortfall_rad"].empty()) a.shortfall = number(n, "shortfall_rad", p);
    if (!n["wobble_rad"].empty()) a.wobble = number(n, "wobble_rad", p);
    if (!n["wobble_phase_rad"].empty()) a.wobble_phase = number(n, "wobble_phase_rad", p);
    const std::string why = a.invalidReason();
    if (!why.empty()) fail(prefix + key, why);
    return a;
  }

  RgbdIntrinsics rgbd(const cv::FileNode& parent, const std::string& key) const {
    const cv::FileNode n = need(parent, key, key);
    RgbdIntrinsics r;
    r.depth = camera(n, "depth", key + ".");
    r.color = camera(n, "color", key + ".");
    r.color_from_depth = pose(n, "color_from_depth", key + ".");
    // Optional: rig.yaml files written before the depth correction have none.
    if (!n["depth_correction"].empty()) {
      const std::string p = key + ".depth_correction.";
      const cv::FileNode c = n["depth_correction"];
      if (!c.isMap()) fail(key + ".depth_correction", "must be a map");
      r.depth_correction.period_m = number(c, "period_m", p);
      r.depth_correction.z_min = number(c, "z_min_m", p);
      r.depth_correction.z_max = number(c, "z_max_m", p);
      const cv::Mat m = matrix(c, "harmonics_mm", p, 0, 0);
      r.depth_correction.harmonics_mm.assign(m.begin<double>(), m.end<double>());
      const std::string why = r.depth_correction.invalidReason();
      if (!why.empty()) fail(key + ".depth_correction", why);
    }
    return r;
  }
};

}  // namespace

std::string RigCalibration::invalidReason() const {
  const std::pair<const char*, const PinholeCamera*> cams[] = {{"front.depth", &front.depth},
                                                               {"front.color", &front.color},
                                                               {"rear.depth", &rear.depth},
                                                               {"rear.color", &rear.color},
                                                               {"projector", &projector}};
  for (const auto& [name, cam] : cams) {
    const std::string why = cam->invalidReason();
    if (!why.empty()) return std::string(name) + ": " + why;
  }
  std::string why = front.depth_correction.invalidReason();
  if (!why.empty()) return "front.depth_correction: " + why;
  why = rear.depth_correction.invalidReason();
  if (!why.empty()) return "rear.depth_correction: " + why;
  why = motors.pan.invalidReason();
  if (!why.empty()) return "motors.pan: " + why;
  why = motors.tilt.invalidReason();
  if (!why.empty()) return "motors.tilt: " + why;
  if (std::abs(motors.pan.direction.dot(motors.tilt.direction)) > 0.99)
    return "motors: pan and tilt axes must not be parallel";
  if (!world_up.allFinite() || std::abs(world_up.norm() - 1.0) > 1e-6)
    return "world_up: must be a unit vector";
  return {};
}

RigCalibration RigCalibration::load(const std::string& path) {
  Reader rd{path};
  if (!fs::exists(path)) rd.fail("", "file not found");
  cv::FileStorage file;
  try {
    if (!file.open(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML))
      rd.fail("", "cannot be opened as OpenCV YAML");
  } catch (const cv::Exception& e) {
    rd.fail("", std::string("not valid OpenCV YAML (truncated or hand-broken?): ") + e.err);
  }
  try {
    const cv::FileNode root = file.root();
    RigCalibration rig;
    const int version = rd.integer(root, "format_version", "");
    if (version > kFormatVersion)
      rd.fail("format_version", "is " + std::to_string(version) + ", this AIR reads up to " +
                                    std::to_string(kFormatVersion) + ": update AIR");
    if (version < 1) rd.fail("format_version", "must be at least 1");
    const cv::FileNode src = root["source"];
    if (!src.empty() && src.isString()) rig.source = static_cast<std::string>(src);
    rig.front = rd.rgbd(root, "front");
    rig.rear = rd.rgbd(root, "rear");
    rig.projector = rd.camera(root, "projector", "");
    const cv::FileNode motors = rd.need(root, "motors", "motors");
    const cv::FileNode order = rd.need(motors, "chain_order", "motors.chain_order");
    const auto parsed =
        order.isString() ? chainOrderFromString(static_cast<std::string>(order)) : std::nullopt;
    if (!parsed) rd.fail("motors.chain_order", "must be pan_outer or tilt_outer");
    rig.motors.order = *parsed;
    rig.motors.pan = rd.axis(motors, "pan", "motors.");
    rig.motors.tilt = rd.axis(motors, "tilt", "motors.");
    rig.front_from_projector = rd.pose(root, "front_from_projector", "");
    rig.world_from_rear = rd.pose(root, "world_from_rear", "");
    rig.world_up = rd.vector3(root, "world_up", "");
    const cv::FileNode res = root["residuals"];
    if (!res.empty()) {
      if (!res.isMap()) rd.fail("residuals", "must be a map of name: number");
      for (const auto& n : res) {
        if (!n.isReal() && !n.isInt()) rd.fail("residuals." + n.name(), "must be a number");
        rig.residuals[n.name()] = static_cast<double>(n);
      }
    }
    const std::string why = rig.invalidReason();
    if (!why.empty()) {
      const auto colon = why.find(':');
      rd.fail(why.substr(0, colon), why.substr(colon + 2));
    }
    return rig;
  } catch (const cv::Exception& e) {
    rd.fail("", std::string("malformed: ") + e.err);
  }
}

void RigCalibration::save(const std::string& path) const {
  const std::string why = invalidReason();
  if (!why.empty())
    throw InvalidInput("refusing to save an invalid rig calibration to " + path + ": " + why);
  const fs::path target(path);
  if (target.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(target.parent_path(), ec);
  }
  const std::string tmp = path + ".tmp";
  try {
    cv::FileStorage file(tmp, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!file.isOpened()) throw FileError(tmp, "", "cannot be written");
    file << "format_version" << kFormatVersion;
    file << "source" << source;
    writeRgbd(file, "front", front);
    writeRgbd(file, "rear", rear);
    writeCamera(file, "projector", projector);
    file << "motors"
         << "{";
    file << "chain_order" << toString(motors.order);
    writeAxis(file, "pan", motors.pan);
    writeAxis(file, "tilt", motors.tilt);
    file << "}";
    writePose(file, "front_from_projector", front_from_projector);
    writePose(file, "world_from_rear", world_from_rear);
    writeVector(file, "world_up", world_up);
    file << "residuals"
         << "{";
    for (const auto& [name, value] : residuals) file << name << value;
    file << "}";
    file.release();
  } catch (const cv::Exception& e) {
    std::remove(tmp.c_str());
    throw FileError(tmp, "", std::string("cannot be written: ") + e.err);
  }
  std::error_code ec;
  if (fs::exists(target)) {
    fs::copy_file(target, path + ".bak", fs::copy_options::overwrite_existing, ec);
    if (ec) throw FileError(path + ".bak", "", "cannot keep the backup: " + ec.message());
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw FileError(path, "", "cannot be replaced: " + ec.message());
  }
}

}  // namespace air

#include "sim/scene.hpp"

#include <yaml-cpp/yaml.h>

#include <unistd.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "sim/noise_hash.hpp"

namespace air::sim {

namespace fs = std::filesystem;

const char* toString(DepthModel m) {
  switch (m) {
    case DepthModel::KinectV2:
      return "kinect_v2";
    case DepthModel::Kinect360:
      return "kinect_360";
    case DepthModel::Ideal:
      return "ideal";
  }
  return "?";
}

ColorImagingConfig defaultColorImaging(DepthModel model) {
  ColorImagingConfig c;
  if (model == DepthModel::Kinect360) {
    // A 640x480 raw Bayer stream (OpenNI2 demosaics it on the host), uncompressed, with a small
    // fixed-focus lens: a smaller aperture than the Kinect v2's, so a deep field.
    c.bayer = true;
    c.jpeg_quality = 0;
    c.aperture_mm = 1.0;
    c.focus_m = 2.0;
  }
  return c;
}

const Material* SceneDescription::findMaterial(const std::string& material_name) const {
  for (const Material& m : materials)
    if (m.name == material_name) return &m;
  return nullptr;
}

std::vector<Eigen::Vector3d> Board::cornerPoints() const {
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) pts.emplace_back(c * square, r * square, 0.0);
  return pts;
}

Eigen::Vector3d Board::surfacePoint(double x, double y) const {
  // The extent: from -square - margin to cols * square + margin (tessellateBoardFace).
  const double x0 = -square - margin, x1 = cols * square + margin;
  const double y0 = -square - margin, y1 = rows * square + margin;
  const double xi = (2.0 * x - x0 - x1) / (x1 - x0);
  const double eta = (2.0 * y - y0 - y1) / (y1 - y0);
  return {x, y, -bow * (1.0 - xi * xi) * (1.0 - eta * eta)};
}

Eigen::Vector2d Board::printOffset(double x, double y) const {
  const auto nc = static_cast<std::size_t>(cols + 2);
  if (print_offsets.size() != nc * static_cast<std::size_t>(rows + 2) || !(square > 0.0))
    return Eigen::Vector2d::Zero();
  // Vertex (c, r) at (c square, r square), c = -1..cols, r = -1..rows.
  const double gx = x / square + 1.0, gy = y / square + 1.0;
  if (!(gx >= 0.0 && gy >= 0.0 && gx <= cols + 1.0 && gy <= rows + 1.0))
    return Eigen::Vector2d::Zero();
  const auto c0 = static_cast<std::size_t>(std::min(std::floor(gx), cols + 0.0));
  const auto r0 = static_cast<std::size_t>(std::min(std::floor(gy), rows + 0.0));
  const double fx = gx - static_cast<double>(c0), fy = gy - static_cast<double>(r0);
  const auto at = [&](std::size_t c, std::size_t r) { return print_offsets[r * nc + c]; };
  return (1.0 - fx) * (1.0 - fy) * at(c0, r0) + fx * (1.0 - fy) * at(c0 + 1, r0) +
         (1.0 - fx) * fy * at(c0, r0 + 1) + fx * fy * at(c0 + 1, r0 + 1);
}

std::vector<Eigen::Vector3d> Board::printedCornerPoints() const {
  std::vector<Eigen::Vector3d> pts = cornerPoints();
  for (Eigen::Vector3d& p : pts) p.head<2>() += printOffset(p.x(), p.y());
  return pts;
}

Eigen::Vector3d personFloorPosition(const Person& person, double t) {
  if (person.path.empty()) return Eigen::Vector3d::Zero();
  double length = 0.0;
  for (std::size_t i = 1; i < person.path.size(); ++i)
    length += (person.path[i] - person.path[i - 1]).norm();
  if (length <= 0.0 || person.speed <= 0.0) return person.path.front();
  // Back and forth: the distance walked folds into [0, length].
  double s = std::fmod(person.speed * std::max(t, 0.0), 2.0 * length);
  if (s > length) s = 2.0 * length - s;
  for (std::size_t i = 1; i < person.path.size(); ++i) {
    const double seg = (person.path[i] - person.path[i - 1]).norm();
    if (s <= seg || i + 1 == person.path.size()) {
      const double f = seg > 0.0 ? std::min(s / seg, 1.0) : 0.0;
      return person.path[i - 1] + f * (person.path[i] - person.path[i - 1]);
    }
    s -= seg;
  }
  return person.path.back();
}

DepthErrors DepthErrors::none() {
  DepthErrors e;
  e.wiggling_mm = 0.0;
  e.pixel_offset_mm = 0.0;
  e.albedo_bias_mm = 0.0;
  e.multipath_gain = 0.0;
  e.multipath_max_mm = 0.0;
  e.correlated_fraction = 0.0;
  e.edge_fattening_px = 0;
  e.warmup_tof_mm = 0.0;
  e.warmup_sl_mm = 0.0;
  return e;
}

DepthErrors Imperfections::activeDepthErrors() const {
  DepthErrors e = depth;
  if (!depth_wiggling) e.wiggling_mm = 0.0;
  if (!depth_pixel_offsets) e.pixel_offset_mm = 0.0;
  if (!depth_albedo_bias) e.albedo_bias_mm = 0.0;
  if (!depth_multipath) e.multipath_gain = e.multipath_max_mm = 0.0;
  if (!depth_correlated_noise) e.correlated_fraction = 0.0;
  if (!depth_edge_fattening) e.edge_fattening_px = 0;
  if (!depth_warmup_drift) e.warmup_tof_mm = e.warmup_sl_mm = 0.0;
  return e;
}

Eigen::Vector3d personHeadCentre(const Person& person, double t, const Eigen::Vector3d& world_up) {
  const double half_height = (person.shaped ? person.head_height_ratio : 1.0) * person.head_radius;
  return personFloorPosition(person, t) + world_up * (person.height - half_height);
}

Eigen::Vector3d personRestForward(const Eigen::Vector3d& world_up) {
  // tessellatePerson's local frame: y = -up, x = y.unitOrthogonal(), forward z = x cross y.
  const Eigen::Vector3d y = -world_up.normalized();
  const Eigen::Vector3d x = y.unitOrthogonal();
  return x.cross(y);
}

Eigen::Isometry3d personPose(const Person& person, double t, const Eigen::Vector3d& world_up,
                             const Eigen::Vector3d& faces) {
  const Eigen::Vector3d up = world_up.normalized();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = personFloorPosition(person, t);
  Eigen::Vector3d to = faces - pose.translation();
  to -= to.dot(up) * up;
  if (to.norm() < 1e-9) return pose;
  const Eigen::Vector3d from = personRestForward(up);
  const double angle = std::atan2(from.cross(to.normalized()).dot(up), from.dot(to.normalized()));
  pose.linear() = Eigen::AngleAxisd(angle, up).toRotationMatrix();
  return pose;
}

Eigen::Vector3d personEyePosition(const Person& person, double t, const Eigen::Vector3d& world_up,
                                  const Eigen::Vector3d& faces) {
  Eigen::Vector3d on_axis =
      personFloorPosition(person, t) + world_up * (person.height - person.eye_below_top);
  Eigen::Vector3d forward = faces - on_axis;
  forward -= forward.dot(world_up) * world_up;
  if (forward.norm() < 1e-9) return on_axis;
  return on_axis + person.eye_forward * forward.normalized();
}

double sheetDisplacement(const Shape& sheet, double x, double y, double t) {
  const SheetMotion& m = sheet.sheet;
  double envelope = 1.0;
  if (m.pinned_top) envelope = std::clamp((y + 0.5 * sheet.size.y()) / sheet.size.y(), 0.0, 1.0);
  return m.amplitude * std::sin(2.0 * kPi * (x / m.wavelength - m.frequency * t)) * envelope;
}

// ------------------------------------------------------------------ resources

std::string resourceDir() {
  if (const char* env = std::getenv("AIR_RESOURCE_DIR"); env != nullptr && env[0] != '\0')
    return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path() / ".." / "share" / "air";
    if (fs::is_directory(installed / "scenes", ec)) return fs::weakly_canonical(installed, ec);
  }
#ifdef AIR_SOURCE_RESOURCE_DIR
  return AIR_SOURCE_RESOURCE_DIR;
#else
  return "resources";
#endif
}

std::vector<std::string> shippedScenes() {
  std::vector<std::string> names;
  std::error_code ec;
  const fs::path dir = fs::path(resourceDir()) / "scenes";
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.is_regular_file() && entry.path().extension() == ".yaml")
      names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

// ------------------------------------------------------------------ reading

namespace {

// A YAML node with the field path that leads to it, so every error names the file, the field
// (e.g. "shapes[2].size") and the line.
class Field {
 public:
  Field(const std::string* file, const YAML::Node& node, std::string path, int line)
      : file_(file), node_(node), path_(std::move(path)), line_(line) {
    if (node_.IsDefined() && node_.Mark().line >= 0) line_ = node_.Mark().line;
  }

  const std::string& path() const { return path_; }
  bool defined() const { return node_.IsDefined() && !node_.IsNull(); }

  [[noreturn]] void fail(const std::string& reason) const {
    std::string why = reason;
    if (line_ >= 0) why += " (line " + std::to_string(line_ + 1) + ")";
    throw FileError(*file_, path_, why);
  }

  void requireMap() const {
    if (!node_.IsMap()) fail("must be a map of key: value");
  }
  /// Rejects keys not in `known`: a misspelt key (or one without its unit suffix) is an error,
  /// not a silently ignored default.
  void allowOnly(std::initializer_list<const char*> known) const {
    requireMap();
    for (const auto& kv : node_) {
      std::string key;
      if (!YAML::convert<std::string>::decode(kv.first, key))
        Field(file_, kv.first, path_, line_).fail("keys must be strings");
      bool ok = false;
      for (const char* k : known) ok = ok || key == k;
      if (!ok) {
        std::string list;
        for (const char* k : known) list += std::string(list.empty() ? "" : ", ") + k;
        Field(file_, kv.first, join(key), line_).fail("unknown key (known here: " + list + ")");
      }
    }
  }

  bool has(const char* key) const {
    requireMap();
    const YAML::Node& n = node_;
    const YAML::Node child = n[key];
    return child.IsDefined() && !child.IsNull();
  }
  Field operator[](const char* key) const {
    requireMap();
    const YAML::Node& n = node_;
    return Field(file_, n[key], join(key), line_);
  }
  Field need(const char* key) const {
    Field f = (*this)[key];
    if (!f.defined()) f.fail("missing");
    return f;
  }

  std::size_t size() const {
    if (!node_.IsSequence()) fail("must be a list");
    return node_.size();
  }
  Field at(std::size_t i) const {
    const YAML::Node& n = node_;
    return Field(file_, n[i], path_ + "[" + std::to_string(i) + "]", line_);
  }

  double number() const {
    double v = 0.0;
    if (!node_.IsScalar() || !YAML::convert<double>::decode(node_, v)) fail("must be a number");
    if (!std::isfinite(v)) fail("must be finite");
    return v;
  }
  double positive() const {
    const double v = number();
    if (!(v > 0.0)) fail("must be positive");
    return v;
  }
  double nonNegative() const {
    const double v = number();
    if (v < 0.0) fail("must not be negative");
    return v;
  }
  int integer() const {
    int v = 0;
    if (!node_.IsScalar() || !YAML::convert<int>::decode(node_, v)) fail("must be an integer");
    return v;
  }
  bool boolean() const {
    bool v = false;
    if (!node_.IsScalar() || !YAML::convert<bool>::decode(node_, v)) fail("must be true or false");
    return v;
  }
  std::string text() const {
    if (!node_.IsScalar()) fail("must be a string");
    return node_.Scalar();
  }
  std::vector<double> numbers() const {
    std::vector<double> v(size());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = at(i).number();
    return v;
  }
  Eigen::Vector3d vector3() const {
    if (!node_.IsSequence() || node_.size() != 3) fail("must be a list of 3 numbers [x, y, z]");
    return {at(0).number(), at(1).number(), at(2).number()};
  }
  Eigen::Vector2d vector2() const {
    if (!node_.IsSequence() || node_.size() != 2) fail("must be a list of 2 numbers");
    return {at(0).number(), at(1).number()};
  }
  Eigen::Vector3f color() const {
    if (!node_.IsSequence() || node_.size() != 3) fail("must be a list of 3 numbers [r, g, b]");
    Eigen::Vector3f c;
    for (int i = 0; i < 3; ++i) {
      const double v = at(static_cast<std::size_t>(i)).number();
      if (v < 0.0 || v > 1.0) at(static_cast<std::size_t>(i)).fail("must be in [0, 1] (linear)");
      c[i] = static_cast<float>(v);
    }
    return c;
  }
  /// A unit vector; up to 1 % off unit length is accepted (and normalised) so hand-written tilted
  /// axes such as [0.02, -1, 0] need no exact normalisation, while typos are still caught.
  Eigen::Vector3d unitVector() const {
    const Eigen::Vector3d v = vector3();
    if (std::abs(v.norm() - 1.0) > 0.01) fail("must be a unit vector (length 1 within 1 %)");
    return v.normalized();
  }

  // Optional values with defaults.
  double number(const char* key, double def) const { return has(key) ? need(key).number() : def; }
  double positive(const char* key, double def) const {
    return has(key) ? need(key).positive() : def;
  }
  double nonNegative(const char* key, double def) const {
    return has(key) ? need(key).nonNegative() : def;
  }
  std::string text(const char* key, const std::string& def) const {
    return has(key) ? need(key).text() : def;
  }
  int integer(const char* key, int def) const { return has(key) ? need(key).integer() : def; }

 private:
  std::string join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  const std::string* file_;
  YAML::Node node_;
  std::string path_;
  int line_ = -1;
};

// ------------------------------------------------------------------ poses

constexpr const char* kPoseKeys[] = {"position", "rotation_deg", "look_at", "face_towards"};

/// position + (rotation_deg | look_at | face_towards). look_at points the frame's +z at a point
/// (cameras); face_towards points its -z (the front face of planes, sheets and boards) at it.
Eigen::Isometry3d readPose(const Field& f, const Eigen::Vector3d& default_position = {0, 0, 0}) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = f.has("position") ? f.need("position").vector3() : default_position;
  const int ways = int(f.has("rotation_deg")) + int(f.has("look_at")) + int(f.has("face_towards"));
  if (ways > 1) f.fail("give only one of rotation_deg, look_at, face_towards");
  const Eigen::Vector3d p = pose.translation();
  if (f.has("rotation_deg")) {
    pose.linear() = rotationFromEulerDegrees(f.need("rotation_deg").vector3());
  } else if (f.has("look_at") || f.has("face_towards")) {
    const bool look = f.has("look_at");
    const Field t = f.need(look ? "look_at" : "face_towards");
    const Eigen::Vector3d target = t.vector3();
    if ((target - p).norm() < 1e-9) t.fail("must differ from position");
    pose = lookAt(p, look ? target : Eigen::Vector3d(2.0 * p - target));
  }
  return pose;
}

std::vector<std::string> poseKeysAnd(std::initializer_list<const char*> more) {
  std::vector<std::string> keys(std::begin(kPoseKeys), std::end(kPoseKeys));
  for (const char* k : more) keys.emplace_back(k);
  return keys;
}

// ------------------------------------------------------------------ cameras

DepthModel readModel(const Field& f) {
  const std::string s = f.text();
  if (s == "kinect_v2") return DepthModel::KinectV2;
  if (s == "kinect_360") return DepthModel::Kinect360;
  if (s == "ideal") return DepthModel::Ideal;
  f.fail("must be kinect_v2, kinect_360 or ideal");
}

PinholeCamera camera(int w, int h, double f, double cx, double cy, std::vector<double> dist) {
  PinholeCamera c;
  c.width = w;
  c.height = h;
  c.fx = c.fy = f;
  c.cx = cx;
  c.cy = cy;
  c.dist = std::move(dist);
  return c;
}

/// Factory-like intrinsics of each model (resources/scenes/README.md lists them). Ideal is a
/// Kinect v2 without lens distortion.
RgbdIntrinsics modelDefaults(DepthModel m) {
  RgbdIntrinsics r;
  if (m == DepthModel::Kinect360) {
    // ~58 x 45 deg depth, IR camera to RGB camera about 2.5 cm along x.
    r.depth = camera(640, 480, 580.0, 319.5, 239.5, {-0.05, 0.10, 0.0, 0.0, 0.0});
    r.color = camera(640, 480, 525.0, 319.5, 239.5, {0.02, -0.06, 0.0, 0.0, 0.0});
    r.color_from_depth.translation() = Eigen::Vector3d(-0.025, 0.0, 0.0);
  } else {
    // ~70.6 x 60 deg depth (fx 365), 1920x1080 color (fx 1060), about 5 cm apart along x.
    r.depth = camera(512, 424, 365.0, 255.5, 211.5, {});
    r.color = camera(1920, 1080, 1060.0, 959.5, 539.5, {});
    if (m == DepthModel::KinectV2) {
      r.depth.dist = {0.09, -0.27, 0.0, 0.0, 0.09};
      r.color.dist = {0.02, -0.04, 0.0, 0.0, 0.0};
    }
    r.color_from_depth.translation() = Eigen::Vector3d(-0.052, 0.0, 0.0);
  }
  return r;
}

PinholeCamera readCamera(const Field& f, PinholeCamera c) {
  f.allowOnly({"width", "height", "fx", "fy", "cx", "cy", "fov_deg", "dist"});
  if (f.has("width")) c.width = f.need("width").integer();
  if (f.has("height")) c.height = f.need("height").integer();
  if (c.width <= 0) f["width"].fail("must be positive");
  if (c.height <= 0) f["height"].fail("must be positive");
  if (f.has("fov_deg") && f.has("fx")) f.fail("give fx or fov_deg, not both");
  if (f.has("fov_deg")) {
    const double fov = f.need("fov_deg").positive();
    if (fov >= 179.0) f["fov_deg"].fail("must be below 179");
    c.fx = 0.5 * c.width / std::tan(0.5 * degToRad(fov));
    c.fy = c.fx;
  }
  if (f.has("fx")) c.fx = c.fy = f.need("fx").positive();
  if (f.has("fy")) c.fy = f.need("fy").positive();
  c.cx = f.number("cx", f.has("width") ? 0.5 * c.width - 0.5 : c.cx);
  c.cy = f.number("cy", f.has("height") ? 0.5 * c.height - 0.5 : c.cy);
  if (f.has("dist")) {
    c.dist = f.need("dist").numbers();
    const std::size_t n = c.dist.size();
    if (n != 0 && n != 4 && n != 5 && n != 8 && n != 12)
      f["dist"].fail(
          "must have 0, 4, 5, 8 or 12 entries (k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4]]])");
  }
  return c;
}

RgbdIntrinsics readRgbd(const Field& f, DepthModel sensor_model) {
  if (!f.defined()) return modelDefaults(sensor_model);
  f.allowOnly({"model", "depth", "color", "color_from_depth"});
  const DepthModel m = f.has("model") ? readModel(f.need("model")) : sensor_model;
  RgbdIntrinsics r = modelDefaults(m);
  if (f.has("depth")) r.depth = readCamera(f.need("depth"), r.depth);
  if (f.has("color")) r.color = readCamera(f.need("color"), r.color);
  if (f.has("color_from_depth")) {
    const Field p = f.need("color_from_depth");
    p.allowOnly({"position", "rotation_deg", "look_at"});
    r.color_from_depth = readPose(p);
  }
  return r;
}

MotorAxis readAxis(const Field& f, const Eigen::Vector3d& default_direction) {
  MotorAxis a = MotorAxis::pure(default_direction);
  if (!f.defined()) return a;
  f.allowOnly({"direction", "point", "gain", "offset_deg"});
  if (f.has("direction")) a.direction = f.need("direction").unitVector();
  if (f.has("point")) a.point = f.need("point").vector3();
  a.gain = f.number("gain", 1.0);
  if (a.gain < 0.5 || a.gain > 2.0) f["gain"].fail("must be between 0.5 and 2");
  a.offset = degToRad(f.number("offset_deg", 0.0));
  return a;
}

PinholeCamera readProjector(const Field& f) {
  // Default: 1280x800, throw ratio 1.5, principal point at the bottom edge (lens shift up).
  PinholeCamera c = camera(1280, 800, 1.5 * 1280, 639.5, 800.0, {});
  if (!f.defined()) return c;
  f.allowOnly({"width", "height", "throw_ratio", "fx", "fy", "cx", "cy", "dist"});
  if (f.has("width")) c.width = f.need("width").integer();
  if (f.has("height")) c.height = f.need("height").integer();
  if (c.width <= 0) f["width"].fail("must be positive");
  if (c.height <= 0) f["height"].fail("must be positive");
  if (f.has("throw_ratio") && f.has("fx")) f.fail("give throw_ratio or fx, not both");
  const double throw_ratio = f.positive("throw_ratio", 1.5);
  c.fx = c.fy = f.has("fx") ? f.need("fx").positive() : throw_ratio * c.width;
  if (f.has("fy")) c.fy = f.need("fy").positive();
  c.cx = f.number("cx", 0.5 * c.width - 0.5);
  c.cy = f.number("cy", 1.0 * c.height);
  if (f.has("dist")) {
    c.dist = f.need("dist").numbers();
    const std::size_t n = c.dist.size();
    if (n != 0 && n != 4 && n != 5 && n != 8 && n != 12)
      f["dist"].fail("must have 0, 4, 5, 8 or 12 entries");
  }
  return c;
}

RigCalibration readRig(const Field& f, const SceneDescription& scene) {
  RigCalibration rig;
  rig.source = "virtual rig truth (scene " + scene.name + ")";
  if (f.defined())
    f.allowOnly({"front", "rear", "pan", "tilt", "chain_order", "projector", "front_from_projector",
                 "world_from_rear", "world_up"});
  const auto sub = [&](const char* key) {
    return f.defined() ? f[key] : Field(&scene.file, YAML::Node(), key, -1);
  };
  rig.front = readRgbd(sub("front"), scene.front_sensor.model);
  rig.rear = readRgbd(sub("rear"), scene.rear_sensor.model);
  rig.motors.pan = readAxis(sub("pan"), Eigen::Vector3d(0, -1, 0));
  rig.motors.tilt = readAxis(sub("tilt"), Eigen::Vector3d(1, 0, 0));
  if (f.defined() && f.has("chain_order")) {
    const Field c = f.need("chain_order");
    const auto order = chainOrderFromString(c.text());
    if (!order) c.fail("must be pan_outer or tilt_outer");
    rig.motors.order = *order;
  }
  if (std::abs(rig.motors.pan.direction.dot(rig.motors.tilt.direction)) > 0.99)
    sub("tilt")["direction"].fail("pan and tilt axes must not be parallel");
  rig.projector = readProjector(sub("projector"));
  // Default: projector 6 cm above the front camera, looking the same way.
  rig.front_from_projector.translation() = Eigen::Vector3d(0.0, -0.06, 0.0);
  if (f.defined() && f.has("front_from_projector")) {
    const Field p = f.need("front_from_projector");
    p.allowOnly({"position", "rotation_deg", "look_at"});
    rig.front_from_projector = readPose(p);
  }
  // Default: rear camera on the base, 15 cm below the front camera, looking backwards.
  rig.world_from_rear.linear() = rotationFromEulerDegrees(Eigen::Vector3d(0, 180, 0));
  rig.world_from_rear.translation() = Eigen::Vector3d(0.0, 0.15, 0.0);
  if (f.defined() && f.has("world_from_rear")) {
    const Field p = f.need("world_from_rear");
    p.allowOnly({"position", "rotation_deg", "look_at"});
    rig.world_from_rear = readPose(p);
  }
  if (f.defined() && f.has("world_up")) rig.world_up = f.need("world_up").unitVector();
  const std::string why = rig.invalidReason();
  if (!why.empty()) {
    const auto colon = why.find(':');
    const std::string field = colon == std::string::npos ? std::string() : why.substr(0, colon);
    Field(&scene.file, YAML::Node(), "rig." + field, -1)
        .fail(colon == std::string::npos ? why : why.substr(colon + 2));
  }
  return rig;
}

Imperfections readImperfections(const Field& f) {
  Imperfections m;
  f.allowOnly({"factory_models",
               "factory_errors",
               "servo_backlash",
               "servo_lag",
               "depth_wiggling",
               "depth_pixel_offsets",
               "depth_albedo_bias",
               "depth_multipath",
               "depth_correlated_noise",
               "depth_edge_fattening",
               "depth_warmup_drift",
               "depth_errors",
               "color_imaging",
               "lens_mismatch",
               "thin_prism",
               "axis_wobble",
               "projector_distortion",
               "projector_black_level",
               "projector_falloff",
               "projector_defocus",
               "person_bodies",
               "board_warp",
               "board_print",
               "print_error_mm"});
  const auto flag = [&f](const char* key, bool& value) {
    if (f.has(key)) value = f.need(key).boolean();
  };
  flag("factory_models", m.factory_models);
  flag("servo_backlash", m.servo_backlash);
  flag("servo_lag", m.servo_lag);
  flag("depth_wiggling", m.depth_wiggling);
  flag("depth_pixel_offsets", m.depth_pixel_offsets);
  flag("depth_albedo_bias", m.depth_albedo_bias);
  flag("depth_multipath", m.depth_multipath);
  flag("depth_correlated_noise", m.depth_correlated_noise);
  flag("depth_edge_fattening", m.depth_edge_fattening);
  flag("depth_warmup_drift", m.depth_warmup_drift);
  flag("color_imaging", m.color_imaging);
  flag("lens_mismatch", m.lens_mismatch);
  flag("axis_wobble", m.axis_wobble);
  flag("projector_distortion", m.projector_distortion);
  flag("projector_black_level", m.projector_black_level);
  flag("projector_falloff", m.projector_falloff);
  flag("projector_defocus", m.projector_defocus);
  flag("person_bodies", m.person_bodies);
  flag("board_warp", m.board_warp);
  flag("board_print", m.board_print);
  m.print_error_mm = f.nonNegative("print_error_mm", m.print_error_mm);
  m.thin_prism = f.nonNegative("thin_prism", m.thin_prism);
  if (f.has("depth_errors")) {
    const Field e = f.need("depth_errors");
    e.allowOnly({"wiggling_mm", "wiggling_period_m", "pixel_offset_mm", "albedo_bias_mm",
                 "multipath_gain", "multipath_max_mm", "multipath_window_px", "correlated_fraction",
                 "correlation_window_px", "edge_fattening_px", "warmup_tof_mm", "warmup_sl_mm",
                 "warmup_tau_s", "warmup_elapsed_s"});
    DepthErrors& x = m.depth;
    x.wiggling_mm = e.nonNegative("wiggling_mm", x.wiggling_mm);
    x.wiggling_period_m = e.positive("wiggling_period_m", x.wiggling_period_m);
    x.pixel_offset_mm = e.nonNegative("pixel_offset_mm", x.pixel_offset_mm);
    x.albedo_bias_mm = e.nonNegative("albedo_bias_mm", x.albedo_bias_mm);
    x.multipath_gain = e.nonNegative("multipath_gain", x.multipath_gain);
    x.multipath_max_mm = e.nonNegative("multipath_max_mm", x.multipath_max_mm);
    x.multipath_window_px = e.integer("multipath_window_px", x.multipath_window_px);
    if (x.multipath_window_px < 3 || x.multipath_window_px > 255)
      e["multipath_window_px"].fail("must be an integer in [3, 255]");
    x.correlated_fraction = e.nonNegative("correlated_fraction", x.correlated_fraction);
    if (x.correlated_fraction > 1.0) e["correlated_fraction"].fail("must be in [0, 1]");
    x.correlation_window_px = e.integer("correlation_window_px", x.correlation_window_px);
    if (x.correlation_window_px < 1 || x.correlation_window_px > 63)
      e["correlation_window_px"].fail("must be an integer in [1, 63]");
    x.edge_fattening_px = e.integer("edge_fattening_px", x.edge_fattening_px);
    if (x.edge_fattening_px < 0 || x.edge_fattening_px > 32)
      e["edge_fattening_px"].fail("must be an integer in [0, 32]");
    x.warmup_tof_mm = e.number("warmup_tof_mm", x.warmup_tof_mm);
    x.warmup_sl_mm = e.number("warmup_sl_mm", x.warmup_sl_mm);
    x.warmup_tau_s = e.positive("warmup_tau_s", x.warmup_tau_s);
    x.warmup_elapsed_s = e.nonNegative("warmup_elapsed_s", x.warmup_elapsed_s);
  }
  if (f.has("factory_errors")) {
    const Field e = f.need("factory_errors");
    e.allowOnly({"depth_focal_pct", "depth_principal_px", "depth_k1", "depth_k2", "color_focal_pct",
                 "color_principal_px", "color_k1", "color_k2", "color_from_depth_deg",
                 "color_from_depth_mm", "rear_scale"});
    FactoryErrors& x = m.factory;
    x.depth_focal_pct = e.nonNegative("depth_focal_pct", x.depth_focal_pct);
    x.depth_principal_px = e.nonNegative("depth_principal_px", x.depth_principal_px);
    x.depth_k1 = e.nonNegative("depth_k1", x.depth_k1);
    x.depth_k2 = e.nonNegative("depth_k2", x.depth_k2);
    x.color_focal_pct = e.nonNegative("color_focal_pct", x.color_focal_pct);
    x.color_principal_px = e.nonNegative("color_principal_px", x.color_principal_px);
    x.color_k1 = e.nonNegative("color_k1", x.color_k1);
    x.color_k2 = e.nonNegative("color_k2", x.color_k2);
    x.color_from_depth_deg = e.nonNegative("color_from_depth_deg", x.color_from_depth_deg);
    x.color_from_depth_mm = e.nonNegative("color_from_depth_mm", x.color_from_depth_mm);
    x.rear_scale = e.nonNegative("rear_scale", x.rear_scale);
    if (x.depth_focal_pct > 10.0 || x.color_focal_pct > 10.0)
      e.fail("focal errors above 10 % are not a factory model");
  }
  return m;
}

/// Imperfections::board_print: each board's square vertices off their places by Gaussian offsets
/// of sigma metres per axis, drawn from the board's print (Board::print, FNV-1a), so one print
/// has one set of errors however many boards hold it.
void drawPrintErrors(std::vector<Board>* boards, double sigma) {
  for (Board& b : *boards) {
    std::uint64_t h = 1469598103934665603ULL;
    const std::string& print = b.print.empty() ? b.name : b.print;
    for (const char ch : print) h = (h ^ static_cast<unsigned char>(ch)) * 1099511628211ULL;
    // Uniforms in (0, 1) from the mixer (noise_hash.hpp), two Gaussians by Box-Muller.
    const auto uniform = [h](std::uint64_t k) {
      return (static_cast<double>(sim::mix64(h + k * 0x9e3779b97f4a7c15ULL) >> 11) + 0.5) /
             9007199254740992.0;
    };
    const auto n = static_cast<std::size_t>(b.cols + 2) * static_cast<std::size_t>(b.rows + 2);
    b.print_offsets.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double radius = std::sqrt(-2.0 * std::log(uniform(2 * i + 1)));
      const double angle = 2.0 * kPi * uniform(2 * i + 2);
      b.print_offsets[i] = sigma * radius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    }
  }
}

/// Model mismatch on purpose (Imperfections::lens_mismatch): every true lens gets thin-prism terms
/// s1..s4 of `size` (a pattern of signs and weights per lens, so no two lenses are alike) unless
/// the scene gives its own 12 coefficients; the projector's only with `projector` (its lens model
/// is projector_distortion's, on by default). The factory models have 5 coefficients; AIR's colour
/// intrinsics fit the terms, its projector and depth models hold them at zero.
void addThinPrism(RigCalibration* truth, double size, bool projector) {
  struct Lens {
    PinholeCamera* camera;
    std::array<double, 4> weights;
  };
  const std::array<Lens, 5> lenses = {{{&truth->front.color, {1.0, -0.4, -0.7, 0.3}},
                                       {&truth->front.depth, {-0.6, 0.2, 0.9, -0.3}},
                                       {&truth->rear.color, {0.8, 0.3, 0.5, -0.4}},
                                       {&truth->rear.depth, {-0.9, -0.3, -0.4, 0.2}},
                                       {&truth->projector, {0.5, -0.2, 1.0, 0.4}}}};
  for (const Lens& lens : lenses) {
    if (lens.camera == &truth->projector && !projector) continue;
    std::vector<double>& d = lens.camera->dist;
    if (d.size() >= 12) continue;
    d.resize(12, 0.0);
    for (std::size_t i = 0; i < 4; ++i) d[8 + i] = size * lens.weights[i];
  }
}

ColorImagingConfig readColorImaging(const Field& f, ColorImagingConfig c) {
  f.allowOnly({"exposure", "full_well", "read_noise", "vignetting", "aperture_mm", "focus_m",
               "exposure_s", "jpeg_quality", "bayer"});
  c.exposure = f.positive("exposure", c.exposure);
  c.full_well = f.positive("full_well", c.full_well);
  c.read_noise = f.nonNegative("read_noise", c.read_noise);
  c.vignetting = f.nonNegative("vignetting", c.vignetting);
  if (c.vignetting >= 1.0) f["vignetting"].fail("must be below 1 (the fraction of light lost)");
  c.aperture_mm = f.nonNegative("aperture_mm", c.aperture_mm);
  c.focus_m = f.positive("focus_m", c.focus_m);
  c.exposure_s = f.nonNegative("exposure_s", c.exposure_s);
  if (f.has("jpeg_quality")) {
    c.jpeg_quality = f.need("jpeg_quality").integer();
    if (c.jpeg_quality < 0 || c.jpeg_quality > 100)
      f["jpeg_quality"].fail("must be 0 (no compression) to 100");
  }
  if (f.has("bayer")) c.bayer = f.need("bayer").boolean();
  return c;
}

SensorConfig readSensor(const Field& f, SensorConfig s) {
  if (!f.defined()) return s;
  f.allowOnly({"model", "noise_scale", "rate_hz", "color"});
  if (f.has("model")) {
    s.model = readModel(f.need("model"));
    s.color = defaultColorImaging(s.model);
  }
  s.noise_scale = f.nonNegative("noise_scale", s.noise_scale);
  s.rate_hz = f.positive("rate_hz", s.rate_hz);
  if (f.has("color")) s.color = readColorImaging(f.need("color"), s.color);
  return s;
}

// ------------------------------------------------------------------ content

float srgbToLinear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

Material readMaterial(const Field& f, const fs::path& scene_dir) {
  f.allowOnly({"name", "type", "albedo", "albedo2", "square", "image", "image_size"});
  Material m;
  m.name = f.need("name").text();
  if (m.name.empty()) f["name"].fail("must not be empty");
  const std::string type = f.text("type", "uniform");
  if (f.has("albedo")) m.albedo = f.need("albedo").color();
  if (type == "uniform") {
    m.pattern = Material::Pattern::Uniform;
  } else if (type == "checker") {
    m.pattern = Material::Pattern::Checker;
    if (f.has("albedo2")) m.albedo2 = f.need("albedo2").color();
    m.square = static_cast<float>(f.need("square").positive());
  } else if (type == "image") {
    m.pattern = Material::Pattern::Image;
    const Field img = f.need("image");
    fs::path p = img.text();
    if (p.is_relative()) p = scene_dir / p;
    m.image_path = p.string();
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) img.fail("image file not found: " + m.image_path);
    const cv::Mat bgr = cv::imread(m.image_path, cv::IMREAD_COLOR);
    if (bgr.empty()) img.fail("cannot be read as an image (PNG or JPEG): " + m.image_path);
    // Printed images are sRGB-encoded; shading works in linear light.
    m.image.create(bgr.rows, bgr.cols, CV_32FC3);
    for (int r = 0; r < bgr.rows; ++r)
      for (int c = 0; c < bgr.cols; ++c) {
        const cv::Vec3b& in = bgr.at<cv::Vec3b>(r, c);
        cv::Vec3f& out = m.image.at<cv::Vec3f>(r, c);
        for (int k = 0; k < 3; ++k) out[k] = srgbToLinear(static_cast<float>(in[2 - k]) / 255.0f);
      }
    const Field sz = f.need("image_size");
    const Eigen::Vector2d s = sz.vector2();
    if (!(s.x() > 0.0) || !(s.y() > 0.0)) sz.fail("must be positive [width, height] in metres");
    m.image_size = s.cast<float>();
  } else {
    f["type"].fail("must be uniform, checker or image");
  }
  if (m.pattern != Material::Pattern::Checker && f.has("albedo2"))
    f["albedo2"].fail("only for type checker");
  if (m.pattern != Material::Pattern::Checker && f.has("square"))
    f["square"].fail("only for type checker");
  if (m.pattern != Material::Pattern::Image && (f.has("image") || f.has("image_size")))
    f.fail("image and image_size are only for type image");
  return m;
}

Shape readShape(const Field& f, std::size_t index, const fs::path& scene_dir) {
  Shape s;
  const Field type = f.need("type");
  const std::string t = type.text();
  std::vector<std::string> keys = poseKeysAnd({"name", "type", "material"});
  if (t == "plane" || t == "sheet") {
    s.kind = t == "plane" ? Shape::Kind::Plane : Shape::Kind::Sheet;
    keys.emplace_back("size");
    if (t == "sheet") keys.emplace_back("motion");
  } else if (t == "box") {
    s.kind = Shape::Kind::Box;
    keys.emplace_back("size");
  } else if (t == "cylinder") {
    s.kind = Shape::Kind::Cylinder;
    keys.emplace_back("radius");
    keys.emplace_back("height");
  } else if (t == "sphere") {
    s.kind = Shape::Kind::Sphere;
    keys.emplace_back("radius");
  } else if (t == "mesh") {
    s.kind = Shape::Kind::Mesh;
    keys.emplace_back("file");
    keys.emplace_back("scale");
  } else {
    type.fail("must be plane, box, cylinder, sphere, mesh or sheet");
  }
  // allowOnly takes an initializer list; check the per-type key set by hand.
  f.requireMap();
  {
    std::set<std::string> known(keys.begin(), keys.end());
    std::string list;
    for (const auto& k : keys) list += (list.empty() ? "" : ", ") + k;
    for (const char* k : {"name", "type", "material", "position", "rotation_deg", "look_at",
                          "face_towards", "size", "motion", "radius", "height", "file", "scale"})
      if (f.has(k) && !known.count(k)) {
        std::string why = "not a key of a ";
        why += t;
        why += " (known: ";
        why += list;
        why += ")";
        f[k].fail(why);
      }
    f.allowOnly({"name", "type", "material", "position", "rotation_deg", "look_at", "face_towards",
                 "size", "motion", "radius", "height", "file", "scale"});
  }
  s.name = f.text("name", t + "_" + std::to_string(index));
  s.material = f.need("material").text();
  s.world_from_object = readPose(f);
  switch (s.kind) {
    case Shape::Kind::Plane:
    case Shape::Kind::Sheet: {
      const Field sz = f.need("size");
      const Eigen::Vector2d v = sz.vector2();
      if (!(v.x() > 0.0) || !(v.y() > 0.0)) sz.fail("must be positive [width, height] in metres");
      s.size = Eigen::Vector3d(v.x(), v.y(), 0.0);
      if (s.kind == Shape::Kind::Sheet && f.has("motion")) {
        const Field m = f.need("motion");
        m.allowOnly({"amplitude", "wavelength", "frequency", "resolution", "pinned_top"});
        s.sheet.amplitude = m.nonNegative("amplitude", s.sheet.amplitude);
        s.sheet.wavelength = m.positive("wavelength", s.sheet.wavelength);
        s.sheet.frequency = m.number("frequency", s.sheet.frequency);
        if (m.has("resolution")) {
          s.sheet.resolution = m.need("resolution").integer();
          if (s.sheet.resolution < 2 || s.sheet.resolution > 2048)
            m["resolution"].fail("must be between 2 and 2048");
        }
        if (m.has("pinned_top")) s.sheet.pinned_top = m.need("pinned_top").boolean();
      }
      break;
    }
    case Shape::Kind::Box: {
      const Field sz = f.need("size");
      const Eigen::Vector3d v = sz.vector3();
      if (!(v.minCoeff() > 0.0)) sz.fail("must be positive [x, y, z] in metres");
      s.size = v;
      break;
    }
    case Shape::Kind::Cylinder:
      s.size = Eigen::Vector3d(f.need("radius").positive(), f.need("height").positive(), 0.0);
      break;
    case Shape::Kind::Sphere:
      s.size = Eigen::Vector3d::Constant(f.need("radius").positive());
      break;
    case Shape::Kind::Mesh: {
      const Field file = f.need("file");
      fs::path p = file.text();
      if (p.is_relative()) p = scene_dir / p;
      s.mesh_path = p.string();
      std::string ext = p.extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (ext != ".obj" && ext != ".stl" && ext != ".ply")
        file.fail("must be an .obj, .stl or .ply");
      std::error_code ec;
      if (!fs::is_regular_file(p, ec)) file.fail("mesh file not found: " + s.mesh_path);
      s.mesh_scale = f.positive("scale", 1.0);
      break;
    }
  }
  return s;
}

Person readPerson(const Field& f, std::size_t index) {
  f.allowOnly({"name", "path", "speed", "height", "body_radius", "head_radius",
               "head_breadth_ratio", "head_height_ratio", "eye_below_top", "eye_forward",
               "material"});
  Person p;
  p.name = f.text("name", "person_" + std::to_string(index));
  const Field path = f.need("path");
  const std::size_t n = path.size();
  if (n == 0) path.fail("needs at least one point");
  for (std::size_t i = 0; i < n; ++i) p.path.push_back(path.at(i).vector3());
  p.speed = f.nonNegative("speed", p.speed);
  p.height = f.positive("height", p.height);
  p.body_radius = f.positive("body_radius", p.body_radius);
  p.head_radius = f.positive("head_radius", p.head_radius);
  if (p.height <= 3.0 * p.head_radius) f["height"].fail("must exceed 3 x head_radius");
  p.head_breadth_ratio = f.positive("head_breadth_ratio", p.head_breadth_ratio);
  if (p.head_breadth_ratio < 0.5 || p.head_breadth_ratio > 1.5)
    f["head_breadth_ratio"].fail("must be in [0.5, 1.5]");
  p.head_height_ratio = f.positive("head_height_ratio", p.head_height_ratio);
  if (p.head_height_ratio < 0.5 || p.head_height_ratio > 1.5)
    f["head_height_ratio"].fail("must be in [0.5, 1.5]");
  p.eye_below_top = f.positive("eye_below_top", p.eye_below_top);
  if (p.eye_below_top >= p.height) f["eye_below_top"].fail("must be below the height");
  p.eye_forward = f.number("eye_forward", p.eye_forward);
  if (std::abs(p.eye_forward) > p.head_radius + 0.05)
    f["eye_forward"].fail("must lie within the head (at most head_radius + 0.05 m)");
  p.material = f.need("material").text();
  return p;
}

Board readBoard(const Field& f, std::size_t index) {
  f.allowOnly({"name", "cols", "rows", "square", "margin", "thickness", "bow_mm", "white", "black",
               "poses", "active_pose", "print"});
  Board b;
  b.name = f.text("name", "board_" + std::to_string(index));
  b.print = f.text("print", b.name);
  b.cols = f.need("cols").integer();
  if (b.cols < 2) f["cols"].fail("must be at least 2 (inner corners)");
  b.rows = f.need("rows").integer();
  if (b.rows < 2) f["rows"].fail("must be at least 2 (inner corners)");
  b.square = f.need("square").positive();
  b.margin = f.nonNegative("margin", b.margin);
  b.thickness = f.positive("thickness", b.thickness);
  b.bow = 1e-3 * f.number("bow_mm", 0.0);
  if (std::abs(b.bow) >= b.thickness)
    f["bow_mm"].fail("must be smaller than the plate's thickness");
  if (f.has("white")) b.white = f.need("white").color();
  if (f.has("black")) b.black = f.need("black").color();
  const Field poses = f.need("poses");
  const std::size_t n = poses.size();
  if (n == 0) poses.fail("needs at least one pose");
  for (std::size_t i = 0; i < n; ++i) {
    const Field p = poses.at(i);
    p.allowOnly({"position", "center", "rotation_deg", "look_at", "face_towards"});
    if (p.has("position") == p.has("center"))
      p.fail("give exactly one of position (first inner corner) or center (of the corners)");
    Eigen::Isometry3d pose =
        readPose(p, p.has("center") ? p.need("center").vector3() : Eigen::Vector3d::Zero());
    if (p.has("center")) {
      // `center` is where the middle of the corner grid goes; the board origin is its first corner.
      const Eigen::Vector3d half(0.5 * (b.cols - 1) * b.square, 0.5 * (b.rows - 1) * b.square, 0);
      pose.translation() -= pose.linear() * half;
    }
    b.poses.push_back(pose);
  }
  if (f.has("active_pose")) {
    const Field a = f.need("active_pose");
    b.active_pose = a.integer();
    if (b.active_pose < -1 || b.active_pose >= static_cast<int>(n))
      a.fail("must be -1 (hidden) or an index into poses");
  }
  return b;
}

SceneDescription parse(const YAML::Node& root, const std::string& file) {
  SceneDescription s;
  s.file = file;
  const fs::path dir = fs::path(file).parent_path();
  const Field top(&s.file, root, "", 0);
  if (!root.IsMap()) top.fail("a scene file must be a map of key: value (empty or truncated?)");
  top.allowOnly({"name", "description", "ambient", "color_noise", "materials", "shapes", "people",
                 "boards", "rig", "front_sensor", "rear_sensor", "projector_light", "servos",
                 "observer", "initial_pan_deg", "initial_tilt_deg", "imperfections"});
  s.name = top.need("name").text();
  s.description = top.text("description", "");
  s.ambient = top.nonNegative("ambient", s.ambient);
  s.color_noise = top.nonNegative("color_noise", s.color_noise);

  if (top.has("materials")) {
    const Field list = top.need("materials");
    for (std::size_t i = 0; i < list.size(); ++i) {
      Material m = readMaterial(list.at(i), dir);
      if (s.findMaterial(m.name) != nullptr)
        list.at(i)["name"].fail("duplicate material " + m.name);
      s.materials.push_back(std::move(m));
    }
  }
  const auto checkMaterial = [&](const Field& item, const std::string& name) {
    if (s.findMaterial(name) == nullptr) {
      std::string known;
      for (const Material& m : s.materials) known += (known.empty() ? "" : ", ") + m.name;
      item["material"].fail("unknown material '" + name +
                            "' (defined: " + (known.empty() ? "none" : known) + ")");
    }
  };
  if (top.has("shapes")) {
    const Field list = top.need("shapes");
    for (std::size_t i = 0; i < list.size(); ++i) {
      s.shapes.push_back(readShape(list.at(i), i, dir));
      checkMaterial(list.at(i), s.shapes.back().material);
    }
  }
  if (top.has("people")) {
    const Field list = top.need("people");
    for (std::size_t i = 0; i < list.size(); ++i) {
      s.people.push_back(readPerson(list.at(i), i));
      checkMaterial(list.at(i), s.people.back().material);
    }
  }
  if (top.has("boards")) {
    const Field list = top.need("boards");
    for (std::size_t i = 0; i < list.size(); ++i) {
      s.boards.push_back(readBoard(list.at(i), i));
      // Boards of one print are one sheet: the same grid.
      const Board& b = s.boards.back();
      for (std::size_t j = 0; j + 1 < s.boards.size(); ++j) {
        const Board& o = s.boards[j];
        if (o.print == b.print && (o.cols != b.cols || o.rows != b.rows || o.square != b.square))
          list.at(i)["print"].fail("names the print of board '" + o.name +
                                   "', whose grid differs (cols, rows or square)");
      }
    }
  }
  s.front_sensor = readSensor(top["front_sensor"], s.front_sensor);
  s.rear_sensor = readSensor(top["rear_sensor"], s.rear_sensor);
  s.truth = readRig(top["rig"], s);

  if (top.has("projector_light")) {
    const Field p = top.need("projector_light");
    p.allowOnly({"brightness", "blur_px", "gamma", "black_level", "falloff_reference_m",
                 "focus_distance_m", "aperture_mm"});
    ProjectorConfig& c = s.projector;
    c.brightness = p.nonNegative("brightness", c.brightness);
    c.blur_px = p.nonNegative("blur_px", c.blur_px);
    c.gamma = p.positive("gamma", c.gamma);
    c.black_level = p.nonNegative("black_level", c.black_level);
    if (c.black_level >= 1.0) p["black_level"].fail("must be below 1 (a fraction of white)");
    c.falloff_reference_m = p.positive("falloff_reference_m", c.falloff_reference_m);
    c.focus_distance_m = p.positive("focus_distance_m", c.focus_distance_m);
    c.aperture_mm = p.nonNegative("aperture_mm", c.aperture_mm);
    if (c.aperture_mm > 100.0) p["aperture_mm"].fail("must be at most 100 (millimetres)");
  }
  if (top.has("servos")) {
    const Field p = top.need("servos");
    p.allowOnly({"quantization_deg", "max_speed_deg_s", "settle_time_s", "backlash_deg",
                 "dead_band_deg", "lag_s", "wobble_deg"});
    s.servos.quantization =
        degToRad(p.nonNegative("quantization_deg", radToDeg(s.servos.quantization)));
    s.servos.max_speed = degToRad(p.positive("max_speed_deg_s", radToDeg(s.servos.max_speed)));
    s.servos.settle_time = p.nonNegative("settle_time_s", s.servos.settle_time);
    s.servos.backlash = degToRad(p.nonNegative("backlash_deg", radToDeg(s.servos.backlash)));
    s.servos.dead_band = degToRad(p.nonNegative("dead_band_deg", radToDeg(s.servos.dead_band)));
    s.servos.wobble = degToRad(p.nonNegative("wobble_deg", radToDeg(s.servos.wobble)));
    if (s.servos.wobble > degToRad(5.0)) p["wobble_deg"].fail("must be within 5 deg");
    s.servos.lag_s = p.nonNegative("lag_s", s.servos.lag_s);
    // The driver waits settle_time after its ramp; a platform still lagging behind then would
    // be captured as at rest.
    if (s.servos.lag_s >= s.servos.settle_time)
      p["lag_s"].fail("must be below settle_time_s (" + std::to_string(s.servos.settle_time) +
                      " s)");
  }
  if (top.has("imperfections")) s.imperfections = readImperfections(top.need("imperfections"));
  if (!s.imperfections.projector_distortion) s.truth.projector.dist.clear();
  for (Person& p : s.people) p.shaped = s.imperfections.person_bodies;
  if (!s.imperfections.board_warp)
    for (Board& b : s.boards) b.bow = 0.0;
  if (s.imperfections.board_print)
    drawPrintErrors(&s.boards, 1e-3 * s.imperfections.print_error_mm);
  if (top.has("observer")) {
    const Field p = top.need("observer");
    p.allowOnly({"eye", "target", "width", "height", "fov_deg"});
    if (p.has("eye")) s.observer.eye = p.need("eye").vector3();
    if (p.has("target")) s.observer.target = p.need("target").vector3();
    if ((s.observer.eye - s.observer.target).norm() < 1e-6)
      p["target"].fail("must differ from eye");
    const int w = p.has("width") ? p.need("width").integer() : s.observer.camera.width;
    const int h = p.has("height") ? p.need("height").integer() : s.observer.camera.height;
    if (w <= 0) p["width"].fail("must be positive");
    if (h <= 0) p["height"].fail("must be positive");
    const double fov = p.positive("fov_deg", 60.0);
    if (fov >= 179.0) p["fov_deg"].fail("must be below 179");
    s.observer.camera = PinholeCamera::fromFov(w, h, fov);
  }
  // The projector's thin prism belongs to its lens model, which projector_distortion turns on.
  if (s.imperfections.lens_mismatch)
    addThinPrism(&s.truth, s.imperfections.thin_prism, s.imperfections.projector_distortion);
  // The true rig's servo model: what a perfect calibration would find for the servos
  // (sim/virtual_servo.hpp): the hysteresis of a platform at rest, backlash plus twice the mean
  // of where in its dead band a servo stops (0.8 of half the band), and the lag.
  for (MotorAxis* a : {&s.truth.motors.pan, &s.truth.motors.tilt}) {
    a->hysteresis =
        s.imperfections.servo_backlash ? s.servos.backlash + 0.8 * s.servos.dead_band : 0.0;
    // The dead band's part: a servo stops 0.4 of the band short on average.
    a->shortfall = s.imperfections.servo_backlash ? 0.4 * s.servos.dead_band : 0.0;
    a->lag_s = s.imperfections.servo_lag ? s.servos.lag_s : 0.0;
    a->wobble = s.imperfections.axis_wobble ? s.servos.wobble : 0.0;
  }
  s.initial_pan = degToRad(top.number("initial_pan_deg", 0.0));
  s.initial_tilt = degToRad(top.number("initial_tilt_deg", 0.0));
  return s;
}

std::string resolveScenePath(const std::string& name_or_path) {
  const fs::path p(name_or_path);
  std::error_code ec;
  if (p.has_extension() || p.has_parent_path() || fs::exists(p, ec)) return name_or_path;
  return (fs::path(resourceDir()) / "scenes" / (name_or_path + ".yaml")).string();
}

}  // namespace

SceneDescription loadScene(const std::string& name_or_path) {
  const std::string file = resolveScenePath(name_or_path);
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) {
    std::string known;
    for (const auto& n : shippedScenes()) known += (known.empty() ? "" : ", ") + n;
    throw FileError(file, "", "scene file not found (shipped scenes: " + known + ")");
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw FileError(file, "",
                    "not valid YAML (truncated or hand-broken?) at line " +
                        std::to_string(e.mark.line + 1) + ", column " +
                        std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  try {
    return parse(root, file);
  } catch (const YAML::Exception& e) {
    // A safety net: the Field accessors check types first, so this is not expected.
    throw FileError(file, "",
                    "malformed at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

}  // namespace air::sim

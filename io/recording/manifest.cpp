#include "recording/manifest.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <system_error>

#include "geometry/errors.hpp"

namespace air::rec {

namespace fs = std::filesystem;

namespace {

// Shortest text that reads back as the same double (so re-recording is byte-identical).
std::string exact(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

void emitCamera(YAML::Emitter& out, const char* key, const PinholeCamera& c) {
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "width" << YAML::Value << c.width;
  out << YAML::Key << "height" << YAML::Value << c.height;
  out << YAML::Key << "fx" << YAML::Value << exact(c.fx);
  out << YAML::Key << "fy" << YAML::Value << exact(c.fy);
  out << YAML::Key << "cx" << YAML::Value << exact(c.cx);
  out << YAML::Key << "cy" << YAML::Value << exact(c.cy);
  out << YAML::Key << "distortion" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const double d : c.dist) out << exact(d);
  out << YAML::EndSeq;
  out << YAML::EndMap;
}

struct Reader {
  std::string path;

  [[noreturn]] void fail(const std::string& field, const std::string& reason) const {
    throw FileError(path, field, reason);
  }

  YAML::Node need(const YAML::Node& parent, const std::string& key,
                  const std::string& field) const {
    const YAML::Node n = parent[key];
    if (!n.IsDefined() || n.IsNull()) fail(field, "missing");
    return n;
  }

  template <typename T>
  T scalar(const YAML::Node& n, const std::string& field, const char* what) const {
    if (!n.IsScalar()) fail(field, std::string("must be ") + what);
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      fail(field, std::string("must be ") + what + ", is '" + n.Scalar() + "'");
    }
  }

  double number(const YAML::Node& parent, const std::string& key, const std::string& prefix) const {
    const std::string field = prefix + key;
    const double v = scalar<double>(need(parent, key, field), field, "a number");
    if (!std::isfinite(v)) fail(field, "must be finite");
    return v;
  }

  long long integer(const YAML::Node& parent, const std::string& key, const std::string& prefix,
                    long long min_value) const {
    const std::string field = prefix + key;
    const long long v = scalar<long long>(need(parent, key, field), field, "an integer");
    if (v < min_value) fail(field, "must be at least " + std::to_string(min_value));
    return v;
  }

  std::string text(const YAML::Node& parent, const std::string& key, const std::string& prefix,
                   bool required) const {
    const std::string field = prefix + key;
    const YAML::Node n = parent[key];
    if (!required && (!n.IsDefined() || n.IsNull())) return {};
    return scalar<std::string>(need(parent, key, field), field, "a string");
  }

  std::vector<double> numbers(const YAML::Node& parent, const std::string& key,
                              const std::string& prefix) const {
    const std::string field = prefix + key;
    const YAML::Node n = need(parent, key, field);
    if (!n.IsSequence()) fail(field, "must be a list of numbers");
    std::vector<double> v;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string f = field + "[" + std::to_string(i) + "]";
      v.push_back(scalar<double>(n[i], f, "a number"));
      if (!std::isfinite(v.back())) fail(f, "must be finite");
    }
    return v;
  }

  PinholeCamera camera(const YAML::Node& parent, const std::string& key,
                       const std::string& prefix) const {
    const std::string p = prefix + key + ".";
    const YAML::Node n = need(parent, key, prefix + key);
    if (!n.IsMap()) fail(prefix + key, "must be a map");
    PinholeCamera c;
    c.width = static_cast<int>(integer(n, "width", p, 1));
    c.height = static_cast<int>(integer(n, "height", p, 1));
    c.fx = number(n, "fx", p);
    c.fy = number(n, "fy", p);
    c.cx = number(n, "cx", p);
    c.cy = number(n, "cy", p);
    c.dist = numbers(n, "distortion", p);
    const std::string why = c.invalidReason();
    if (!why.empty()) fail(prefix + key, why);
    return c;
  }

  Eigen::Isometry3d pose(const YAML::Node& parent, const std::string& key,
                         const std::string& prefix) const {
    const std::string field = prefix + key;
    const std::vector<double> v = numbers(parent, key, prefix);
    if (v.size() != 16) fail(field, "must be 16 numbers (a 4x4 matrix, row by row)");
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m(r, c) = v[static_cast<std::size_t>(r * 4 + c)];
    if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() != 0.0)
      fail(field, "last row must be 0 0 0 1");
    const Eigen::Matrix3d rot = m.topLeftCorner<3, 3>();
    // The file keeps all digits, so a rotation read back is orthonormal to rounding (1e-9).
    if ((rot.transpose() * rot - Eigen::Matrix3d::Identity()).norm() > 1e-9 ||
        rot.determinant() < 0.0)
      fail(field, "rotation part is not a rotation matrix");
    Eigen::Isometry3d t;
    t.matrix() = m;  // kept bit for bit: no re-orthonormalisation
    return t;
  }
};

}  // namespace

const CameraEntry* Manifest::findCamera(const std::string& name) const {
  for (const CameraEntry& c : cameras)
    if (c.name == name) return &c;
  return nullptr;
}

void Manifest::save(const std::string& path) const {
  YAML::Emitter out;
  out << YAML::Comment(
             "AIR recording manifest. Cameras are in the TUM RGB-D layout: <camera>/rgb/*.png "
             "(8-bit BGR),\n<camera>/depth/*.png (16-bit, depth_scale units per metre, 0 = no "
             "measurement), rgb.txt, depth.txt;\n<camera>/frames.txt pairs them (sequence, depth "
             "and color time in ns). Lengths in metres,\nangles in radians, color_from_depth is a "
             "4x4 matrix row by row.")
      << YAML::Newline;
  out << YAML::BeginMap;
  out << YAML::Key << "format_version" << YAML::Value << format_version;
  out << YAML::Key << "creator" << YAML::Value << YAML::DoubleQuoted << creator;
  out << YAML::Key << "description" << YAML::Value << YAML::DoubleQuoted << description;
  out << YAML::Key << "rig" << YAML::Value << YAML::DoubleQuoted << rig_file;
  out << YAML::Key << "motors" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "file" << YAML::Value << YAML::DoubleQuoted << motors_file;
  out << YAML::Key << "readings" << YAML::Value << motor_readings;
  out << YAML::EndMap;
  out << YAML::Key << "cameras" << YAML::Value << YAML::BeginSeq;
  for (const CameraEntry& c : cameras) {
    out << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << YAML::DoubleQuoted << c.name;
    out << YAML::Key << "source" << YAML::Value << YAML::DoubleQuoted << c.source;
    out << YAML::Key << "frames" << YAML::Value << c.frames;
    out << YAML::Key << "depth_frames" << YAML::Value << c.depth_frames;
    out << YAML::Key << "color_frames" << YAML::Value << c.color_frames;
    out << YAML::Key << "depth_scale" << YAML::Value << exact(c.depth_scale);
    out << YAML::Key << "intrinsics" << YAML::Value << YAML::BeginMap;
    emitCamera(out, "depth", c.intrinsics.depth);
    emitCamera(out, "color", c.intrinsics.color);
    out << YAML::Key << "color_from_depth" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    const Eigen::Matrix4d& m = c.intrinsics.color_from_depth.matrix();
    for (int r = 0; r < 4; ++r)
      for (int col = 0; col < 4; ++col) out << exact(m(r, col));
    out << YAML::EndSeq;
    out << YAML::EndMap;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::EndMap;
  if (!out.good()) throw FileError(path, "", "cannot be emitted: " + out.GetLastError());

  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << out.c_str() << '\n';
    f.close();
    if (!f) {
      std::remove(tmp.c_str());
      throw FileError(tmp, "", "cannot be written");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw FileError(path, "", "cannot be replaced: " + ec.message());
  }
}

Manifest Manifest::load(const std::string& path) {
  Reader rd{path};
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) rd.fail("", "file not found (not a finished recording?)");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::ParserException& e) {
    // The line is the best "field" a syntax error has.
    rd.fail("line " + std::to_string(e.mark.line + 1),
            "not valid YAML (truncated or hand-broken?): " + e.msg);
  } catch (const YAML::Exception& e) {
    rd.fail("", std::string("cannot be read: ") + e.what());
  }
  if (!root.IsMap()) rd.fail("format_version", "missing (the file is not a manifest map)");

  Manifest m;
  // format_version first: a newer layout may differ in everything else.
  const long long version = rd.integer(root, "format_version", "", 1);
  if (version > kFormatVersion)
    rd.fail("format_version", "is " + std::to_string(version) + ", this AIR reads up to " +
                                  std::to_string(kFormatVersion) + ": update AIR");
  m.format_version = static_cast<int>(version);
  m.creator = rd.text(root, "creator", "", true);
  m.description = rd.text(root, "description", "", false);
  m.rig_file = rd.text(root, "rig", "", false);

  const YAML::Node motors = root["motors"];
  if (motors.IsDefined() && !motors.IsNull()) {
    if (!motors.IsMap()) rd.fail("motors", "must be a map with file and readings");
    m.motors_file = rd.text(motors, "file", "motors.", false);
    m.motor_readings = static_cast<std::size_t>(rd.integer(motors, "readings", "motors.", 0));
    if (m.motors_file.empty() && m.motor_readings > 0)
      rd.fail("motors.file", "missing, but motors.readings is not 0");
  }

  const YAML::Node cams = rd.need(root, "cameras", "cameras");
  if (!cams.IsSequence()) rd.fail("cameras", "must be a list");
  std::set<std::string> names;
  for (std::size_t i = 0; i < cams.size(); ++i) {
    const std::string p = "cameras[" + std::to_string(i) + "].";
    const YAML::Node n = cams[i];
    if (!n.IsMap()) rd.fail(p.substr(0, p.size() - 1), "must be a map");
    CameraEntry c;
    c.name = rd.text(n, "name", p, true);
    if (!isValidCameraName(c.name))
      rd.fail(p + "name", "'" + c.name + "' is not a camera name (1-64 of A-Z a-z 0-9 _ -)");
    if (!names.insert(c.name).second) rd.fail(p + "name", "'" + c.name + "' appears twice");
    c.source = rd.text(n, "source", p, true);
    c.frames = static_cast<std::size_t>(rd.integer(n, "frames", p, 0));
    c.depth_frames = static_cast<std::size_t>(rd.integer(n, "depth_frames", p, 0));
    c.color_frames = static_cast<std::size_t>(rd.integer(n, "color_frames", p, 0));
    if (c.depth_frames > c.frames) rd.fail(p + "depth_frames", "exceeds frames");
    if (c.color_frames > c.frames) rd.fail(p + "color_frames", "exceeds frames");
    c.depth_scale = rd.number(n, "depth_scale", p);
    if (c.depth_scale != kDepthScale)
      rd.fail(p + "depth_scale", "is " + exact(c.depth_scale) + ", only 5000 is supported");
    const YAML::Node in = rd.need(n, "intrinsics", p + "intrinsics");
    if (!in.IsMap()) rd.fail(p + "intrinsics", "must be a map");
    c.intrinsics.depth = rd.camera(in, "depth", p + "intrinsics.");
    c.intrinsics.color = rd.camera(in, "color", p + "intrinsics.");
    c.intrinsics.color_from_depth = rd.pose(in, "color_from_depth", p + "intrinsics.");
    m.cameras.push_back(std::move(c));
  }
  return m;
}

}  // namespace air::rec

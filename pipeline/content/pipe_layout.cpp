#include "content/pipe_layout.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "content/yaml_field.hpp"
#include "geometry/errors.hpp"
#include "geometry/pose.hpp"

namespace air {

namespace fs = std::filesystem;

namespace {
std::string formatMetres(double v) {
  std::ostringstream s;
  s << v << " m";
  return s.str();
}
}  // namespace

PipeSegment PipeSegment::straight(double length_m) {
  PipeSegment s;
  s.kind = Kind::Straight;
  s.length_m = length_m;
  return s;
}

PipeSegment PipeSegment::bendToward(double bend_radius_m, double angle_rad,
                                    const Eigen::Vector3d& toward) {
  PipeSegment s;
  s.kind = Kind::Bend;
  s.bend_radius_m = bend_radius_m;
  s.angle_rad = angle_rad;
  s.turn = toward;
  return s;
}

PipeSegment PipeSegment::bendAbout(double bend_radius_m, double angle_rad,
                                   const Eigen::Vector3d& axis) {
  PipeSegment s = bendToward(bend_radius_m, angle_rad, axis);
  s.turn_is_axis = true;
  return s;
}

std::string PipeSpec::invalidReason() const {
  if (!(radius_m > 0.0) || !std::isfinite(radius_m)) return "radius: must be positive";
  if (!start.allFinite()) return "start: must be finite";
  if (!direction.allFinite() || direction.norm() < 1e-9)
    return "direction: must be a non-zero direction";
  if (segments.empty()) return "segments: must list at least one segment";
  Eigen::Vector3d t = direction.normalized();
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const PipeSegment& s = segments[i];
    const std::string where = "segments[" + std::to_string(i) + "].";
    if (s.kind == PipeSegment::Kind::Straight) {
      if (!(s.length_m > 0.0) || !std::isfinite(s.length_m))
        return where + "length: must be positive";
      continue;
    }
    if (!std::isfinite(s.bend_radius_m) || !(s.bend_radius_m > radius_m))
      return where + "radius: the bend's radius must exceed the pipe's radius (" +
             formatMetres(radius_m) + ")";
    if (!(s.angle_rad > 0.0) || !(s.angle_rad <= 2.0 * kPi + 1e-12))
      return where + "angle: must be in (0, 360] degrees";
    // Only the turn's part across the pipe counts; along the pipe (within ~0.06 deg) there is
    // no plane to bend in.
    if (!s.turn.allFinite() || s.turn.norm() < 1e-9 ||
        (s.turn - s.turn.dot(t) * t).norm() < 1e-3 * s.turn.norm())
      return where + (s.turn_is_axis ? "axis" : "toward") +
             ": must not be (nearly) along the pipe's direction there";
    const Eigen::Vector3d perp = (s.turn - s.turn.dot(t) * t).normalized();
    const Eigen::Vector3d towards = s.turn_is_axis ? Eigen::Vector3d(perp.cross(t)) : perp;
    t = Eigen::AngleAxisd(s.angle_rad, t.cross(towards).normalized()) * t;
  }
  return {};
}

double PipeSpec::length() const {
  double sum = 0.0;
  for (const PipeSegment& s : segments)
    sum += s.kind == PipeSegment::Kind::Straight ? s.length_m : s.bend_radius_m * s.angle_rad;
  return sum;
}

namespace {

PipeSegment readSegment(const YamlField& f) {
  f.allowOnly({"straight", "bend"});
  if (f.has("straight") == f.has("bend")) f.fail("give exactly one of straight or bend");
  if (f.has("straight")) {
    const YamlField s = f.need("straight");
    s.allowOnly({"length"});
    return PipeSegment::straight(s.need("length").positive());
  }
  const YamlField b = f.need("bend");
  b.allowOnly({"radius", "angle_deg", "toward", "axis"});
  if (b.has("toward") == b.has("axis")) b.fail("give exactly one of toward or axis");
  const double radius = b.need("radius").positive();
  const YamlField angle = b.need("angle_deg");
  const double deg = angle.positive();
  if (deg > 360.0) angle.fail("must be at most 360");
  if (b.has("toward"))
    return PipeSegment::bendToward(radius, degToRad(deg), b.need("toward").direction());
  return PipeSegment::bendAbout(radius, degToRad(deg), b.need("axis").direction());
}

PipeSpec readPipe(const YamlField& f, std::size_t index) {
  f.allowOnly({"name", "radius", "color", "start", "direction", "caps", "segments"});
  PipeSpec p;
  p.name = f.has("name") ? f.need("name").text() : "pipe " + std::to_string(index);
  p.radius_m = f.need("radius").positive();
  if (f.has("color")) p.color = f.need("color").color();
  p.start = f.need("start").vector3();
  p.direction = f.need("direction").direction();
  if (f.has("caps")) p.caps = f.need("caps").boolean();
  const YamlField segs = f.need("segments");
  if (segs.size() == 0) segs.fail("must list at least one segment");
  for (std::size_t i = 0; i < segs.size(); ++i) p.segments.push_back(readSegment(segs.at(i)));
  // What needs the whole pipe (a bend tighter than the pipe, a turn along the pipe there) is
  // checked on the result and reported at the segment's field.
  if (const std::string why = p.invalidReason(); !why.empty()) {
    const auto colon = why.find(": ");
    if (colon == std::string::npos) f.fail(why);
    const std::string field = why.substr(0, colon);
    const std::string reason = why.substr(colon + 2);
    // "segments[2].radius" -> the YAML path "segments[2].bend.radius".
    const auto dot = field.find("].");
    if (field.rfind("segments[", 0) == 0 && dot != std::string::npos) {
      const std::size_t i = std::stoul(field.substr(9, dot - 9));
      const YamlField seg = segs.at(i);
      const std::string key = field.substr(dot + 2);
      if (seg.has("bend"))
        seg.need("bend")[key == "angle" ? "angle_deg" : key.c_str()].fail(reason);
      if (seg.has("straight")) seg.need("straight")[key.c_str()].fail(reason);
      seg.fail(reason);
    }
    f[field.c_str()].fail(reason);
  }
  return p;
}

MeshPlacement readMesh(const YamlField& f, const fs::path& base) {
  f.allowOnly({"file", "position", "rotation_deg", "scale", "color"});
  MeshPlacement m;
  const YamlField file = f.need("file");
  const fs::path p = file.text();
  if (p.empty()) file.fail("must name a mesh file");
  m.file = (p.is_absolute() ? p : base / p).lexically_normal().string();
  if (f.has("position")) m.world_from_mesh.translation() = f.need("position").vector3();
  if (f.has("rotation_deg"))
    m.world_from_mesh.linear() = rotationFromEulerDegrees(f.need("rotation_deg").vector3());
  if (f.has("scale")) m.scale = f.need("scale").positive();
  if (f.has("color")) m.color = f.need("color").color();
  return m;
}

}  // namespace

PipeLayout loadPipeLayout(const std::string& path) {
  const YAML::Node root = loadYamlFile(path, "pipe layout file");
  PipeLayout layout;
  layout.file = path;
  try {
    const YamlField f(&layout.file, root, "");
    if (!root.IsMap()) f.fail("must be a map with name, pipes and meshes");
    f.allowOnly({"name", "description", "pipes", "meshes"});
    layout.name = f.need("name").text();
    if (f.has("description")) layout.description = f.need("description").text();
    if (!f.has("pipes") && !f.has("meshes")) f.fail("lists neither pipes nor meshes");
    if (f.has("pipes")) {
      const YamlField pipes = f.need("pipes");
      for (std::size_t i = 0; i < pipes.size(); ++i)
        layout.pipes.push_back(readPipe(pipes.at(i), i));
    }
    if (f.has("meshes")) {
      const fs::path base = fs::path(path).parent_path();
      const YamlField meshes = f.need("meshes");
      for (std::size_t i = 0; i < meshes.size(); ++i)
        layout.meshes.push_back(readMesh(meshes.at(i), base));
    }
  } catch (const YAML::Exception& e) {
    // A safety net: the accessors check types first, so this is not expected.
    throw FileError(path, "",
                    "malformed at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return layout;
}

}  // namespace air

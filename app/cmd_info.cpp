// air info FILE|DIR: what a rig.yaml or a recording holds.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "calibration/rig_comparison.hpp"
#include "command.hpp"
#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "recording/player.hpp"
#include "rig/rig_calibration.hpp"
#include "summaries.hpp"

namespace air::app {

namespace {

namespace fs = std::filesystem;

struct InfoOptions {
  std::string path;
  std::string against;
  std::string json;
};

// Angle between an axis and its ideal direction, degrees (0 for the paper's model).
double degreesFromIdeal(const Eigen::Vector3d& dir, const Eigen::Vector3d& ideal) {
  const double c = std::clamp(dir.normalized().dot(ideal), -1.0, 1.0);
  return radToDeg(std::acos(c));
}

nlohmann::json vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

nlohmann::json cameraJson(const PinholeCamera& c) {
  return {{"width", c.width},
          {"height", c.height},
          {"fx", c.fx},
          {"fy", c.fy},
          {"cx", c.cx},
          {"cy", c.cy},
          {"distortion", c.dist},
          {"horizontal_fov_deg", radToDeg(2.0 * std::atan2(0.5 * c.width, c.fx))}};
}

nlohmann::json poseJson(const Eigen::Isometry3d& t) {
  return {{"translation_m", vec(t.translation())},
          {"rotation_deg", radToDeg(Eigen::AngleAxisd(t.rotation()).angle())}};
}

nlohmann::json axisJson(const MotorAxis& a, const Eigen::Vector3d& ideal) {
  return {{"direction", vec(a.direction)},
          {"point_m", vec(a.point)},
          {"gain", a.gain},
          {"offset_deg", radToDeg(a.offset)},
          {"wobble_deg", radToDeg(a.wobble)},
          {"wobble_phase_deg", radToDeg(a.wobble_phase)},
          {"tilt_from_ideal_deg", degreesFromIdeal(a.direction, ideal)}};
}

nlohmann::json rigJson(const RigCalibration& rig, const std::string& path) {
  nlohmann::json j;
  j["kind"] = "rig";
  j["file"] = path;
  j["source"] = rig.source;
  j["cameras"] = {{"front.depth", cameraJson(rig.front.depth)},
                  {"front.color", cameraJson(rig.front.color)},
                  {"rear.depth", cameraJson(rig.rear.depth)},
                  {"rear.color", cameraJson(rig.rear.color)}};
  j["front_color_from_depth"] = poseJson(rig.front.color_from_depth);
  j["rear_color_from_depth"] = poseJson(rig.rear.color_from_depth);
  j["motors"] = {{"chain_order", toString(rig.motors.order)},
                 {"pan", axisJson(rig.motors.pan, Eigen::Vector3d(0, -1, 0))},
                 {"tilt", axisJson(rig.motors.tilt, Eigen::Vector3d(1, 0, 0))}};
  const PinholeCamera& p = rig.projector;
  nlohmann::json proj = cameraJson(p);
  // Lens shift: principal point offset from the image centre, in image widths / heights.
  proj["lens_shift"] = {(p.cx - 0.5 * p.width) / p.width, (p.cy - 0.5 * p.height) / p.height};
  proj["throw_ratio"] = p.fx / p.width;
  proj["front_from_projector"] = poseJson(rig.front_from_projector);
  j["projector"] = proj;
  j["world_from_rear"] = poseJson(rig.world_from_rear);
  j["world_up"] = vec(rig.world_up);
  j["residuals"] = rig.residuals;
  return j;
}

void printCamera(std::ostream& out, const std::string& name, const PinholeCamera& c) {
  char buf[256];
  std::snprintf(
      buf, sizeof buf, "  %-12s %4dx%-4d  fx %.2f fy %.2f  cx %.2f cy %.2f  (%.1f deg wide)%s\n",
      name.c_str(), c.width, c.height, c.fx, c.fy, c.cx, c.cy,
      radToDeg(2.0 * std::atan2(0.5 * c.width, c.fx)), c.hasDistortion() ? "  distorted" : "");
  out << buf;
}

void printAxis(std::ostream& out, const char* name, const MotorAxis& a,
               const Eigen::Vector3d& ideal) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "  %-5s direction (%+.4f %+.4f %+.4f), %.2f deg from ideal; point (%+.1f %+.1f "
                "%+.1f) mm; gain %.4f, offset %+.3f deg\n",
                name, a.direction.x(), a.direction.y(), a.direction.z(),
                degreesFromIdeal(a.direction, ideal), a.point.x() * 1e3, a.point.y() * 1e3,
                a.point.z() * 1e3, a.gain, radToDeg(a.offset));
  out << buf;
  if (a.wobble != 0.0) {
    std::snprintf(
        buf, sizeof buf, "        wobble %.3f deg x sin(angle) about (%+.4f %+.4f %+.4f)\n",
        radToDeg(a.wobble), a.wobbleAcross().x(), a.wobbleAcross().y(), a.wobbleAcross().z());
    out << buf;
  }
}

void printRig(const RigCalibration& rig, const std::string& path) {
  std::ostream& out = std::cout;
  out << "rig calibration " << path << "\n";
  out << "source: " << (rig.source.empty() ? "(not given)" : rig.source) << "\n";
  out << "cameras:\n";
  printCamera(out, "front.depth", rig.front.depth);
  printCamera(out, "front.color", rig.front.color);
  printCamera(out, "rear.depth", rig.rear.depth);
  printCamera(out, "rear.color", rig.rear.color);
  out << "motors (" << toString(rig.motors.order) << "):\n";
  printAxis(out, "pan", rig.motors.pan, Eigen::Vector3d(0, -1, 0));
  printAxis(out, "tilt", rig.motors.tilt, Eigen::Vector3d(1, 0, 0));
  const PinholeCamera& p = rig.projector;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "projector: %dx%d, throw ratio %.2f, lens shift %+.3f x %+.3f (of width, "
                "height), %.1f mm from the front camera\n",
                p.width, p.height, p.fx / p.width, (p.cx - 0.5 * p.width) / p.width,
                (p.cy - 0.5 * p.height) / p.height,
                rig.front_from_projector.translation().norm() * 1e3);
  out << buf;
  std::snprintf(buf, sizeof buf, "world up: (%+.4f %+.4f %+.4f)\n", rig.world_up.x(),
                rig.world_up.y(), rig.world_up.z());
  out << buf;
  out << "residuals:" << (rig.residuals.empty() ? " none\n" : "\n");
  for (const auto& [name, value] : rig.residuals) out << "  " << name << ": " << value << "\n";
}

int run(const InfoOptions& o) {
  fs::path p(o.path);
  std::error_code ec;
  if (!fs::exists(p, ec)) throw FileError(o.path, "", "not found");
  if (fs::is_regular_file(p, ec) && p.filename() == "manifest.yaml") p = p.parent_path();
  if (fs::is_directory(p, ec)) {
    const rec::Player player(p.string());
    printRecording(std::cout, player);
    writeJson(o.json, recordingJson(player));
    return 0;
  }
  const RigCalibration rig = RigCalibration::load(o.path);
  printRig(rig, o.path);
  nlohmann::json j = rigJson(rig, o.path);
  if (!o.against.empty()) {
    // The figures `air calibrate all --sim` reports against the truth, here against any rig.
    const RigCalibration other = RigCalibration::load(o.against);
    const RigErrors e = compareRigs(rig, other);
    std::cout << "against " << o.against << " (both in the commanded-zero gauge):\n";
    nlohmann::json err;
    for (const auto& [name, value] : e.table()) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "  %-40s %10.4f\n", name.c_str(), value);
      std::cout << buf;
      err[name] = value;
    }
    j["against"] = {{"file", o.against}, {"errors", err}};
  }
  writeJson(o.json, j);
  return 0;
}

void attach(CLI::App& sub, Action& chosen) {
  auto o = std::make_shared<InfoOptions>();
  sub.add_option("path", o->path, "A rig.yaml, or a recording folder (or its manifest.yaml)")
      ->required()
      ->type_name("FILE|DIR");
  sub.add_option("--against", o->against,
                 "A second rig.yaml to compare the first with, in the figures `air calibrate all "
                 "--sim` reports against the truth (e.g. the virtual rig's truth that `air sim "
                 "render` writes, or an earlier calibration of the same rig)")
      ->type_name("FILE");
  addJsonOption(sub, o->json);
  sub.callback([o, &chosen] { chosen = [o] { return run(*o); }; });
}

}  // namespace

Command infoCommand() {
  return {"info",
          "Show what a rig.yaml (cameras, motor axes, projector, residuals) or a recording "
          "holds",
          attach};
}

}  // namespace air::app

#include "console/console_settings.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>

#include "console/yaml_file.hpp"
#include "geometry/errors.hpp"

namespace air::console {

namespace {

constexpr double kDeg = M_PI / 180.0;

std::string outOfRange(const char* field, double lo, double hi) {
  return std::string(field) + ": must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) +
         "]";
}

}  // namespace

std::string ConsoleSettings::invalidReason() const {
  struct Range {
    const char* name;
    double value, lo, hi;
  };
  const Range ranges[] = {{"pan_deg", pan_deg, -170.0, 170.0},
                          {"tilt_deg", tilt_deg, -60.0, 60.0},
                          {"temporal_frames", static_cast<double>(temporal_frames), 1.0, 30.0},
                          {"max_hole_radius_px", max_hole_radius_px, 0.0, 60.0},
                          {"eye_below_top_m", eye_below_top_m, 0.0, 0.25},
                          {"eye_forward_m", eye_forward_m, -0.1, 0.15},
                          {"latency_ms", latency_ms, 0.0, 300.0},
                          {"panorama_yaw_deg", panorama_yaw_deg, -180.0, 180.0},
                          {"panorama_pitch_deg", panorama_pitch_deg, -80.0, 80.0}};
  for (const Range& r : ranges)
    if (!(r.value >= r.lo && r.value <= r.hi)) return outOfRange(r.name, r.lo, r.hi);
  return {};
}

bool ConsoleSettings::surfaceDiffers(const ConsoleSettings& o) const {
  return depth_filter != o.depth_filter || temporal_frames != o.temporal_frames ||
         hole_fill != o.hole_fill || max_hole_radius_px != o.max_hole_radius_px;
}

void writeTextAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f) throw FileError(path, "", "cannot be written");
    f << text;
    if (!f) throw FileError(path, "", "cannot be written");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw FileError(path, "", "cannot be written: " + ec.message());
}

void saveConsoleSettings(const ConsoleSettings& s, const std::string& path) {
  YAML::Emitter e;
  e << YAML::Comment("AIR console settings (air console --settings FILE)") << YAML::BeginMap;
  e << YAML::Key << "app" << YAML::Value << toString(s.app);
  e << YAML::Key << "pan_deg" << YAML::Value << s.pan_deg;
  e << YAML::Key << "tilt_deg" << YAML::Value << s.tilt_deg;
  e << YAML::Key << "depth_filter" << YAML::Value << s.depth_filter;
  e << YAML::Key << "temporal_frames" << YAML::Value << s.temporal_frames;
  e << YAML::Key << "hole_fill" << YAML::Value << s.hole_fill;
  e << YAML::Key << "max_hole_radius_px" << YAML::Value << s.max_hole_radius_px;
  e << YAML::Key << "eye_below_top_m" << YAML::Value << s.eye_below_top_m;
  e << YAML::Key << "eye_forward_m" << YAML::Value << s.eye_forward_m;
  e << YAML::Key << "latency_ms" << YAML::Value << s.latency_ms;
  e << YAML::Key << "panorama_yaw_deg" << YAML::Value << s.panorama_yaw_deg;
  e << YAML::Key << "panorama_pitch_deg" << YAML::Value << s.panorama_pitch_deg;
  e << YAML::EndMap;
  writeTextAtomically(path, std::string(e.c_str()) + "\n");
}

ConsoleSettings loadConsoleSettings(const std::string& path) {
  const YAML::Node root = loadYamlFile(path);
  ConsoleSettings s;
  if (root.IsNull()) return s;
  if (!root.IsMap()) throw FileError(path, "", "must be a map of settings");
  using Setter = std::function<void(const YAML::Node&)>;
  const std::map<std::string, Setter> setters = {
      {"app", [&](const YAML::Node& n) { s.app = contentKindFromString(n.as<std::string>()); }},
      {"pan_deg", [&](const YAML::Node& n) { s.pan_deg = n.as<double>(); }},
      {"tilt_deg", [&](const YAML::Node& n) { s.tilt_deg = n.as<double>(); }},
      {"depth_filter", [&](const YAML::Node& n) { s.depth_filter = n.as<bool>(); }},
      {"temporal_frames", [&](const YAML::Node& n) { s.temporal_frames = n.as<int>(); }},
      {"hole_fill", [&](const YAML::Node& n) { s.hole_fill = n.as<bool>(); }},
      {"max_hole_radius_px", [&](const YAML::Node& n) { s.max_hole_radius_px = n.as<double>(); }},
      {"eye_below_top_m", [&](const YAML::Node& n) { s.eye_below_top_m = n.as<double>(); }},
      {"eye_forward_m", [&](const YAML::Node& n) { s.eye_forward_m = n.as<double>(); }},
      {"latency_ms", [&](const YAML::Node& n) { s.latency_ms = n.as<double>(); }},
      {"panorama_yaw_deg", [&](const YAML::Node& n) { s.panorama_yaw_deg = n.as<double>(); }},
      {"panorama_pitch_deg", [&](const YAML::Node& n) { s.panorama_pitch_deg = n.as<double>(); }},
  };
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    const auto it = setters.find(key);
    if (it == setters.end()) throw FileError(path, key, "unknown setting");
    try {
      it->second(kv.second);
    } catch (const YAML::Exception& e) {
      throw FileError(path, key,
                      "wrong type (line " + std::to_string(kv.second.Mark().line + 1) + ")");
    } catch (const InvalidInput& e) {
      throw FileError(path, key, e.what());
    }
  }
  if (const std::string why = s.invalidReason(); !why.empty()) {
    const auto colon = why.find(':');
    throw FileError(path, why.substr(0, colon), why.substr(colon + 2));
  }
  return s;
}

FramePipelineOptions applySettings(const ConsoleSettings& s, FramePipelineOptions o) {
  o.content = s.app;
  o.surface.filter = s.depth_filter;
  o.surface.filter_options.temporal_frames = s.temporal_frames;
  o.surface.fill = s.hole_fill;
  o.surface.fill_options.max_hole_radius_px = s.max_hole_radius_px;
  o.head.head.eye_below_top = s.eye_below_top_m;
  o.head.head.eye_forward = s.eye_forward_m;
  o.head.viewer.display_latency = s.latency_ms / 1000.0;
  o.content_options.panorama.yaw_rad = s.panorama_yaw_deg * kDeg;
  o.content_options.panorama.pitch_rad = s.panorama_pitch_deg * kDeg;
  return o;
}

}  // namespace air::console

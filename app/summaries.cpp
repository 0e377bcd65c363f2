#include "summaries.hpp"

#include <algorithm>
#include <cstdio>

#include "geometry/pose.hpp"

namespace air::app {

namespace {

std::optional<Timestamp> frameTime(const rec::FrameIndex& f) {
  return f.depth_time ? f.depth_time : f.color_time;
}

}  // namespace

double cameraSpanSeconds(const std::vector<rec::FrameIndex>& frames) {
  std::optional<Timestamp> first, last;
  for (const auto& f : frames) {
    const auto t = frameTime(f);
    if (!t) continue;
    if (!first) first = t;
    last = t;
  }
  return first ? toSeconds(*last - *first) : 0.0;
}

nlohmann::json recordingJson(const rec::Player& player) {
  const rec::Manifest& m = player.manifest();
  nlohmann::json j;
  j["kind"] = "recording";
  j["folder"] = player.folder();
  j["format_version"] = m.format_version;
  j["creator"] = m.creator;
  j["description"] = m.description;
  nlohmann::json cams = nlohmann::json::object();
  for (const rec::CameraEntry& c : m.cameras) {
    const auto& frames = player.frames(c.name);
    nlohmann::json cj;
    cj["source"] = c.source;
    cj["frames"] = c.frames;
    cj["depth_frames"] = c.depth_frames;
    cj["color_frames"] = c.color_frames;
    cj["depth_size"] = {c.intrinsics.depth.width, c.intrinsics.depth.height};
    cj["color_size"] = {c.intrinsics.color.width, c.intrinsics.color.height};
    cj["depth_scale"] = c.depth_scale;
    cj["span_s"] = cameraSpanSeconds(frames);
    if (!frames.empty()) {
      const auto t0 = frameTime(frames.front());
      cj["first_time_ns"] = t0 ? nlohmann::json(*t0) : nlohmann::json();
    }
    cams[c.name] = cj;
  }
  j["cameras"] = cams;
  j["motors"] = {{"file", m.motors_file}, {"readings", m.motor_readings}};
  j["rig"] = {{"file", m.rig_file},
              {"source", player.rig() ? player.rig()->source : std::string()}};
  return j;
}

void printRecording(std::ostream& out, const rec::Player& player) {
  const rec::Manifest& m = player.manifest();
  out << "recording " << player.folder() << " (format " << m.format_version << ", by " << m.creator
      << ")\n";
  if (!m.description.empty()) out << "description: " << m.description << "\n";
  out << "cameras:\n";
  for (const rec::CameraEntry& c : m.cameras) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "  %-8s %zu frames over %.3f s; depth %dx%d (%zu), color %dx%d (%zu); from %s\n",
                  c.name.c_str(), c.frames, cameraSpanSeconds(player.frames(c.name)),
                  c.intrinsics.depth.width, c.intrinsics.depth.height, c.depth_frames,
                  c.intrinsics.color.width, c.intrinsics.color.height, c.color_frames,
                  c.source.c_str());
    out << buf;
  }
  out << "motors: "
      << (m.motors_file.empty()
              ? std::string("none")
              : std::to_string(m.motor_readings) + " readings in " + m.motors_file)
      << "\n";
  out << "rig: "
      << (m.rig_file.empty() ? std::string("none")
                             : m.rig_file + " (" + (player.rig() ? player.rig()->source : "") + ")")
      << "\n";
}

}  // namespace air::app

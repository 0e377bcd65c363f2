// air play DIR: plays a recording back through the same ports the pipeline uses and reports what
// came out; with --out it re-records what it plays (byte-identical: how bit-exactness is shown).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>

#include "command.hpp"
#include "depth_images.hpp"
#include "geometry/pose.hpp"
#include "recording/player.hpp"
#include "recording/recorder.hpp"
#include "summaries.hpp"

namespace air::app {

namespace {

struct PlayOptions {
  std::string dir;
  std::string out;
  bool force = false;
  std::string json;
};

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  nlohmann::json json() const {
    if (lo > hi) return nullptr;
    return {lo, hi};
  }
};

int run(const PlayOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const rec::Player player(o.dir);
  const rec::Manifest& m = player.manifest();
  std::unique_ptr<rec::Recorder> out;
  if (!o.out.empty()) {
    rec::RecorderOptions ro;
    ro.overwrite = o.force;
    ro.creator = m.creator;  // a re-recording is the same recording, byte for byte
    ro.description = m.description;
    out = std::make_unique<rec::Recorder>(o.out, ro);
    for (const rec::CameraEntry& c : m.cameras) out->addCamera(c.name, c.source, c.intrinsics);
    if (player.hasRig()) out->copyRig(player.rigPath());
  }

  nlohmann::json report;
  report["command"] = "play";
  report["folder"] = o.dir;
  nlohmann::json cams = nlohmann::json::object();
  std::cout << "playing " << o.dir << "\n";
  for (const rec::CameraEntry& c : m.cameras) {
    auto src = player.camera(c.name);
    std::size_t frames = 0, depth_frames = 0, color_frames = 0;
    std::optional<Timestamp> first, last;
    double valid_sum = 0.0;
    Range depth_m;
    while (auto f = src->grab()) {
      ++frames;
      if (!f->depth.empty()) {
        ++depth_frames;
        valid_sum += validDepthFraction(f->depth);
        double lo = 0.0, hi = 0.0;
        cv::minMaxLoc(f->depth, nullptr, &hi);
        if (hi > 0.0) {
          cv::minMaxLoc(f->depth, &lo, nullptr, nullptr, nullptr, f->depth > 0.0f);
          depth_m.add(lo);
          depth_m.add(hi);
        }
      }
      if (!f->color.empty()) ++color_frames;
      const Timestamp t = f->depth.empty() ? f->color_time : f->depth_time;
      if (!first) first = t;
      last = t;
      if (out) out->write(c.name, *f);
    }
    const double span = first ? toSeconds(*last - *first) : 0.0;
    const double rate = span > 0.0 ? static_cast<double>(frames - 1) / span : 0.0;
    const double valid = depth_frames ? valid_sum / static_cast<double>(depth_frames) : 0.0;
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "  %-8s %zu frames (%zu depth, %zu color) over %.3f s = %.2f Hz; depth valid "
                  "%.1f%%\n",
                  c.name.c_str(), frames, depth_frames, color_frames, span, rate, 100.0 * valid);
    std::cout << buf;
    cams[c.name] = {{"source", c.source},
                    {"frames", frames},
                    {"depth_frames", depth_frames},
                    {"color_frames", color_frames},
                    {"span_s", span},
                    {"frame_rate_hz", rate},
                    {"first_time_ns", first ? nlohmann::json(*first) : nlohmann::json()},
                    {"valid_depth_fraction", valid},
                    {"depth_range_m", depth_m.json()}};
  }
  report["cameras"] = cams;

  Range pan, tilt;
  std::size_t moving = 0;
  for (const MotorReading& r : player.motors()) {
    pan.add(radToDeg(r.pan));
    tilt.add(radToDeg(r.tilt));
    if (r.moving) ++moving;
    if (out) out->writeMotors(r);
  }
  const auto& mr = player.motors();
  const double motor_span = mr.empty() ? 0.0 : toSeconds(mr.back().time - mr.front().time);
  report["motors"] = {{"readings", mr.size()},
                      {"moving_readings", moving},
                      {"span_s", motor_span},
                      {"pan_range_deg", pan.json()},
                      {"tilt_range_deg", tilt.json()}};
  if (mr.empty()) {
    std::cout << "  motors   none\n";
  } else {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "  motors   %zu readings over %.3f s; pan %.2f..%.2f deg, tilt %.2f..%.2f deg; "
                  "moving in %zu\n",
                  mr.size(), motor_span, pan.lo, pan.hi, tilt.lo, tilt.hi, moving);
    std::cout << buf;
  }
  report["rig"] = player.hasRig() ? nlohmann::json(player.rigPath()) : nlohmann::json();
  if (out) {
    out->finish();
    report["re_recorded_to"] = o.out;
    std::cout << "re-recorded to " << o.out << "\n";
  }
  report["elapsed_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  writeJson(o.json, report);
  return 0;
}

void attach(CLI::App& sub, Action& chosen) {
  auto o = std::make_shared<PlayOptions>();
  sub.add_option("dir", o->dir, "The recording folder")->required()->type_name("DIR");
  sub.add_option("--out", o->out, "Re-record what is played into DIR2 (byte-identical)")
      ->type_name("DIR2");
  sub.add_flag("--force", o->force, "Let --out overwrite a folder that is not empty");
  addJsonOption(sub, o->json);
  sub.callback([o, &chosen] { chosen = [o] { return run(*o); }; });
}

}  // namespace

Command playCommand() {
  return {"play",
          "Play a recording back through the pipeline's ports and report frames, rates, depth "
          "validity and motor range",
          attach};
}

}  // namespace air::app

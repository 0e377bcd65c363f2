// air record --sim: records both cameras of the virtual rig and its motors into a recording
// folder (design.md §7); with --pan-sweep-deg the platform pans during the recording.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>

#include "command.hpp"
#include "depth_images.hpp"
#include "geometry/pose.hpp"
#include "recording/recorder.hpp"
#include "sim/scene.hpp"
#include "sim/virtual_rig.hpp"
#include "sim_helpers.hpp"

namespace air::app {

namespace {

using SteadyClockT = std::chrono::steady_clock;

struct RecordOptions {
  bool sim = false;
  std::string scene = "room";
  int frames = 30;
  std::string out;
  std::uint64_t seed = 1;
  double pan_sweep_deg = 0.0;
  bool force = false;
  std::string json;
};

int run(const RecordOptions& o) {
  if (!o.sim) throw InvalidInput("only the virtual rig can be recorded so far: pass --sim");
  if (o.frames < 1) throw InvalidInput("--frames must be at least 1");
  const auto t_start = SteadyClockT::now();
  sim::SceneDescription scene = sim::loadScene(o.scene);
  sim::VirtualRig rig(scene, o.seed);

  rec::RecorderOptions ro;
  ro.overwrite = o.force;
  ro.creator = versionString() + " record --sim";
  char desc[256];
  std::snprintf(desc, sizeof desc, "virtual rig, scene %s, seed %llu, pan sweep %g deg",
                scene.name.c_str(), static_cast<unsigned long long>(o.seed), o.pan_sweep_deg);
  ro.description = desc;
  rec::Recorder recorder(o.out, ro);
  RgbdSource* sources[2] = {&rig.front(), &rig.rear()};
  const char* names[2] = {"front", "rear"};
  for (int c = 0; c < 2; ++c)
    recorder.addCamera(names[c], sources[c]->name(), sources[c]->intrinsics());
  recorder.saveRig(rig.truth());

  PanTiltDrive& drive = rig.motors();
  const PanTiltLimits lim = drive.limits();
  double valid_sum[2] = {0.0, 0.0};
  double grab_ms = 0.0, write_ms = 0.0;
  std::size_t readings = 0;
  double pan_lo = std::numeric_limits<double>::infinity(), pan_hi = -pan_lo;
  Timestamp last_motor = std::numeric_limits<Timestamp>::min();
  const int every = std::max(1, o.frames / 20);
  for (int i = 0; i < o.frames; ++i) {
    // One sine period over the recording: the pan sweeps +-A/2 about the scene's start pan.
    const double phase = 2.0 * kPi * static_cast<double>(i) / static_cast<double>(o.frames);
    const double pan =
        std::clamp(scene.initial_pan + 0.5 * degToRad(o.pan_sweep_deg) * std::sin(phase),
                   lim.pan_min, lim.pan_max);
    drive.command(pan, scene.initial_tilt);
    for (int c = 0; c < 2; ++c) {
      const auto t0 = SteadyClockT::now();
      const std::optional<RgbdFrame> f = sources[c]->grab();
      grab_ms += msSince<SteadyClockT>(t0);
      if (!f) throw DeviceError(sources[c]->name() + ": delivered no frame");
      const auto t1 = SteadyClockT::now();
      recorder.write(names[c], *f);
      valid_sum[c] += validDepthFraction(f->depth);
      // A reading at each frame's time (the drive stamps it with the rig's clock).
      const MotorReading m = drive.read();
      if (m.time > last_motor) {
        recorder.writeMotors(m);
        last_motor = m.time;
        ++readings;
        pan_lo = std::min(pan_lo, m.pan);
        pan_hi = std::max(pan_hi, m.pan);
      }
      write_ms += msSince<SteadyClockT>(t1);
    }
    if ((i + 1) % every == 0 || i + 1 == o.frames) {
      char line[160];
      std::snprintf(line, sizeof line, "recorded frame %d/%d  t = %.3f s  pan %+.1f deg\n", i + 1,
                    o.frames, toSeconds(rig.now()), radToDeg(pan));
      std::cout << line << std::flush;
    }
  }
  const rec::Manifest m = recorder.finish();
  const double n = static_cast<double>(o.frames);
  nlohmann::json report;
  report["command"] = "record";
  report["source"] = "virtual rig";
  report["scene"] = scene.name;
  report["seed"] = o.seed;
  report["frames"] = o.frames;
  report["out"] = o.out;
  report["pan_sweep_deg"] = o.pan_sweep_deg;
  for (int c = 0; c < 2; ++c)
    report["cameras"][names[c]] = {{"source", sources[c]->name()},
                                   {"frames", m.cameras[static_cast<std::size_t>(c)].frames},
                                   {"valid_depth_fraction", valid_sum[c] / n}};
  report["motors"] = {
      {"readings", readings},
      {"pan_range_deg",
       readings ? nlohmann::json{radToDeg(pan_lo), radToDeg(pan_hi)} : nlohmann::json()}};
  report["timings_ms"] = {{"grab_per_frame", grab_ms / n},
                          {"write_per_frame", write_ms / n},
                          {"total", msSince<SteadyClockT>(t_start)}};
  writeJson(o.json, report);
  std::cout << "wrote recording " << o.out << " (" << o.frames << " frames of front and rear, "
            << readings << " motor readings)\n";
  return 0;
}

void attach(CLI::App& sub, Action& chosen) {
  auto o = std::make_shared<RecordOptions>();
  sub.add_flag("--sim", o->sim, "Record the virtual rig (the only source so far)");
  sub.add_option("--scene", o->scene, "Shipped scene name or scene .yaml file")
      ->capture_default_str();
  sub.add_option("--frames", o->frames, "Frames per camera")->capture_default_str();
  sub.add_option("--out", o->out, "Recording folder (must be new or empty)")
      ->required()
      ->type_name("DIR");
  sub.add_option("--seed", o->seed, "Noise seed of the virtual rig")->capture_default_str();
  sub.add_option("--pan-sweep-deg", o->pan_sweep_deg,
                 "Pan the platform through A degrees (+-A/2, one sine period) while recording")
      ->type_name("A")
      ->capture_default_str();
  sub.add_flag("--force", o->force, "Overwrite a folder that is not empty");
  addJsonOption(sub, o->json);
  sub.footer(
      "Writes DIR/manifest.yaml (last), DIR/rig.yaml, DIR/motors.txt and, per camera, "
      "DIR/<camera>/{rgb,depth}/<t>.png with rgb.txt, depth.txt (TUM RGB-D layout, depth 16-bit "
      "at 5000 per metre) and frames.txt.");
  sub.callback([o, &chosen] { chosen = [o] { return run(*o); }; });
}

}  // namespace

Command recordCommand() {
  return {"record", "Record cameras and motors into a recording folder (--sim: the virtual rig)",
          attach};
}

}  // namespace air::app

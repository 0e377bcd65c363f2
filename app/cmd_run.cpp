// air run: the whole live loop. --sim runs it on the virtual rig (sensors, motors, head, both
// passes, the projector image fed back into the virtual world); without --headless the projector
// output shows in a GLFW window.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

#include "command.hpp"
#include "content_files/content_loader.hpp"
#include "geometry/errors.hpp"
#include "rig/rig_calibration.hpp"
#include "runner/live_run.hpp"
#include "runner/projector_window.hpp"
#include "runner/sim_run.hpp"
#include "sim/scene.hpp"
#include "sim_helpers.hpp"

namespace air::app {

namespace {

struct RunOptions {
  bool sim = false;
  std::string front, rear, servos;
  double pan_deg = 0.0, tilt_deg = 0.0;
  std::string scene = "living_room";
  std::string app = "checker";
  std::string content_file;
  std::string rig;
  bool headless = false;
  int frames = 0;  // 0: 90 headless, until closed in a window
  std::string out;
  bool force = false;
  bool observer = false;
  bool opengl = false;
  bool no_fill = false;
  bool fusion = false;
  double pan_sweep_deg = 0.0;
  std::uint64_t seed = 1;
  std::string monitor;
  std::string json;
};

nlohmann::json stageJson(const sim::SimRunReport& r) {
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [name, s] : r.stages)
    stages[name] = {{"median_ms", s.median_ms}, {"mean_ms", s.mean_ms}, {"max_ms", s.max_ms}};
  return stages;
}

void printReport(const RunOptions& o, const sim::SimRunReport& r) {
  std::cout << "run: " << r.frames << " frames of " << r.scene << " (" << r.renderer
            << " correction, " << r.rig_source << ") in " << r.seconds
            << " s: " << r.frames_per_second << " frames per second"
            << (o.observer ? " with the observer view" : " (observer view off)") << "\n";
  for (const auto& [name, s] : r.stages)
    if (s.max_ms > 0.0)
      std::cout << "  " << name << ": median " << s.median_ms << " ms, max " << s.max_ms << " ms\n";
  std::cout << "  dropped frames (30 Hz sensors, at this rate): " << r.dropped_frames << "\n";
  if (!std::isnan(r.eye_rms_m))
    std::cout << "  tracked eye vs true eye: RMS " << r.eye_rms_m * 100.0 << " cm\n";
  for (const std::string& s : r.statuses) std::cout << "  status seen: " << s << "\n";
  nlohmann::json j = {{"scene", r.scene},
                      {"renderer", r.renderer},
                      {"rig", r.rig_source},
                      {"frames", r.frames},
                      {"seconds", r.seconds},
                      {"frames_per_second", r.frames_per_second},
                      {"dropped_frames", r.dropped_frames},
                      {"observer", o.observer},
                      {"frames_with_image", r.frames_with_image},
                      {"stages", stageJson(r)},
                      {"statuses", r.statuses},
                      {"saved", r.saved.size()}};
  if (!std::isnan(r.eye_rms_m)) j["eye_rms_m"] = r.eye_rms_m;
  writeJson(o.json, j);
}

bool progress(int i, const FrameOutput& out, ProjectorWindow* window) {
  if (window) window->show(out.projector_image);
  if (i % 30 == 0)
    std::cerr << "frame " << i << ": surface " << out.timings.surface_ms << " ms, head "
              << out.timings.head_ms << " ms, correction " << out.timings.correction_ms << " ms"
              << (out.status.empty() ? "" : "  [" + out.status + "]") << "\n";
  return !(window && window->closed());
}

// On a real rig: the devices by name, the calibrated rig.yaml.
int runLive(const RunOptions& o) {
  if (o.front.empty())
    throw InvalidInput(
        "run needs --sim (the virtual rig) or --front DEVICE with --rig FILE (a real rig; "
        "`air devices` lists the names)");
  if (o.rig.empty()) throw InvalidInput("run --front needs --rig FILE (a calibrated rig.yaml)");
  if (o.observer || !o.out.empty() || o.pan_sweep_deg > 0.0)
    throw InvalidInput("--observer, --out and --pan-sweep-deg are for the virtual rig (--sim)");
  sim::LiveRunOptions lo;
  lo.rig = RigCalibration::load(o.rig);
  lo.front = o.front;
  lo.rear = o.rear;
  lo.drive = o.servos;
  lo.fixed.pan = o.pan_deg * M_PI / 180.0;
  lo.fixed.tilt = o.tilt_deg * M_PI / 180.0;
  lo.opengl = o.opengl;
  lo.frames = o.frames > 0 ? o.frames : (o.headless ? 90 : 1000000);
  lo.pipeline.content = contentKindFromString(o.app);
  lo.pipeline.surface.fill = !o.no_fill;
  lo.pipeline.surface.fusion = o.fusion;
  lo.assets = loadContentAssets(lo.pipeline.content, o.content_file, sim::resourceDir());
  std::unique_ptr<ProjectorWindow> window;
  if (!o.headless) {
    ProjectorWindowOptions wo;
    wo.monitor = o.monitor;
    wo.width = lo.rig.projector.width;
    wo.height = lo.rig.projector.height;
    window = std::make_unique<ProjectorWindow>(wo);
    std::cerr << "projector window: " << window->description() << " (Esc or close to stop)\n";
  }
  lo.on_frame = [&](int i, const FrameOutput& out) { return progress(i, out, window.get()); };
  lo.log = [](const std::string& line) { std::cerr << line << "\n"; };
  printReport(o, sim::runLive(lo));
  return 0;
}

int run(const RunOptions& o) {
  if (!o.sim) return runLive(o);
  if (!o.front.empty() || !o.rear.empty() || !o.servos.empty())
    throw InvalidInput("--front, --rear and --servos name real devices: not with --sim");
  if (!o.headless && !o.out.empty() && o.frames == 0)
    throw InvalidInput("--out with a window needs --frames (how many to save)");
  sim::SimRunOptions so;
  so.scene = o.scene;
  so.seed = o.seed;
  so.frames = o.frames > 0 ? o.frames : (o.headless ? 90 : 1000000);
  so.observer = o.observer;
  so.opengl = o.opengl;
  so.pan_sweep_deg = o.pan_sweep_deg;
  so.pipeline.content = contentKindFromString(o.app);
  so.pipeline.surface.fill = !o.no_fill;
  so.pipeline.surface.fusion = o.fusion;
  if (!o.rig.empty()) so.rig = RigCalibration::load(o.rig);
  if (!o.out.empty()) {
    prepareOutputFolder(o.out, o.force);
    so.out_dir = o.out;
  }
  // The content's files (panorama image, pipe layout) are read once, before the loop.
  so.assets = loadContentAssets(so.pipeline.content, o.content_file, sim::resourceDir());

  std::unique_ptr<ProjectorWindow> window;
  if (!o.headless) {
    const sim::SceneDescription scene = sim::loadScene(o.scene);
    ProjectorWindowOptions wo;
    wo.monitor = o.monitor;
    wo.width = scene.truth.projector.width;
    wo.height = scene.truth.projector.height;
    window = std::make_unique<ProjectorWindow>(wo);
    std::cerr << "projector window: " << window->description() << " (Esc or close to stop)\n";
  }
  so.on_frame = [&](int i, const FrameOutput& out, const cv::Mat* /*view*/) {
    return progress(i, out, window.get());
  };
  printReport(o, sim::runSimulation(so));
  return 0;
}

void attach(CLI::App& sub, Action& chosen) {
  auto o = std::make_shared<RunOptions>();
  sub.add_flag("--sim", o->sim, "Run on the virtual rig");
  sub.add_option("--front", o->front,
                 "A real rig's front RGB-D camera, by the name `air devices` gives (openni2, "
                 "openni2:URI, FILE.oni, freenect:N); needs --rig")
      ->type_name("DEVICE");
  sub.add_option("--rear", o->rear, "The rear RGB-D camera for head tracking (default: none)")
      ->type_name("DEVICE");
  sub.add_option("--servos", o->servos,
                 "The pan/tilt board (firmata:/dev/ttyACM0, maestro; default: a fixed platform)")
      ->type_name("DEVICE");
  sub.add_option("--pan-deg", o->pan_deg,
                 "The platform's pan (degrees): --servos moves there first (and parks at the "
                 "end); without --servos the platform is taken to stand there");
  sub.add_option("--tilt-deg", o->tilt_deg, "The platform's tilt (degrees), as --pan-deg");
  sub.add_option("--scene", o->scene, "Shipped scene name or scene .yaml file")
      ->capture_default_str();
  sub.add_option("--app", o->app, "What to show: checker, panorama or pipes")
      ->capture_default_str();
  sub.add_option("--content", o->content_file,
                 "The panorama image or pipe layout (default: the shipped demo)")
      ->type_name("FILE");
  sub.add_option(
         "--rig", o->rig,
         "A calibrated rig.yaml (--sim: default the scene's true rig; a real rig needs one)")
      ->type_name("FILE");
  sub.add_flag("--headless", o->headless, "No window: run --frames frames and report");
  sub.add_option("--frames", o->frames, "Frames to run (headless default 90)");
  sub.add_option("--out", o->out, "Save projector frames (and observer views) here")
      ->type_name("DIR");
  sub.add_flag("--force", o->force, "Write into a folder that is not empty");
  sub.add_flag("--observer", o->observer,
               "Render the observer's view (what the user sees) every frame");
  sub.add_flag("--gl", o->opengl, "Correct with the OpenGL renderer (default: CPU reference)");
  sub.add_flag("--no-fill", o->no_fill, "Correct on raw depth (no hole filling)");
  sub.add_flag("--fusion", o->fusion, "Fuse views from earlier pan/tilt positions");
  sub.add_option("--pan-sweep-deg", o->pan_sweep_deg,
                 "Sweep the platform this far (degrees, peak to peak) during the run");
  sub.add_option("--seed", o->seed, "Noise seed")->capture_default_str();
  sub.add_option("--projector-monitor", o->monitor,
                 "Monitor for the projector window (index or name)");
  addJsonOption(sub, o->json);
  sub.footer(
      "Prints per-stage times (median and max, ms), the frame rate and the frames a 30 Hz "
      "sensor would drop at that rate. --json FILE writes the same as JSON.");
  sub.callback([o, &chosen] { chosen = [o] { return run(*o); }; });
}

}  // namespace

Command runCommand() {
  return {"run",
          "The live loop: surface, head, content, correction (--sim: on the virtual rig; "
          "--front DEVICE --rig FILE: on a real rig)",
          attach};
}

}  // namespace air::app

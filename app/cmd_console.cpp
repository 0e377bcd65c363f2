// air console: the operator console (one VTK window: the 3D world view, the warped projector
// image, the rear camera's view or the calibration wizard, the controls and the status line) and
// the projector output in its own window. On the virtual rig; scripts drive it for tests and
// demos (--script FILE --screenshot DIR).
#include <algorithm>
#include <fstream>
#include <iostream>
#include <memory>

#include "command.hpp"
#include "console/console_engine.hpp"
#include "console/console_window.hpp"

namespace air::app {

namespace {

struct ConsoleCliOptions {
  bool sim = true;
  console::ConsoleOptions engine;
  console::ConsoleWindowOptions window;
  std::string settings;
  std::string app;
  bool no_projector = false;
  std::string json;
};

/// A failure before the window is up goes to the log file too (the window cannot show it).
void logStartupFailure(const std::string& log_file, const std::string& what) {
  if (log_file.empty()) return;
  std::ofstream f(log_file, std::ios::app);
  f << "0.00 ERROR console did not start: " << what << "\n";
}

int runConsole(const ConsoleCliOptions& o);

int run(const ConsoleCliOptions& o) {
  try {
    return runConsole(o);
  } catch (const std::exception& e) {
    logStartupFailure(o.engine.log_file, e.what());
    throw;
  }
}

int runConsole(const ConsoleCliOptions& o) {
  console::ConsoleOptions eo = o.engine;
  if (!o.settings.empty()) {
    eo.settings = console::loadConsoleSettings(o.settings);
  }
  if (!o.app.empty()) eo.settings.app = contentKindFromString(o.app);
  console::ConsoleWindowOptions wo = o.window;
  wo.projector = !o.no_projector;
  if (!o.settings.empty()) wo.settings_file = o.settings;
  console::ConsoleEngine engine(eo);
  console::ConsoleWindow window(engine, wo);
  engine.start();
  const int code = window.run();
  engine.stop();
  const console::ConsoleWindowStats& st = window.stats();
  std::vector<double> ms = st.render_ms;
  double median = 0.0;
  if (!ms.empty()) {
    std::nth_element(ms.begin(), ms.begin() + static_cast<std::ptrdiff_t>(ms.size() / 2), ms.end());
    median = ms[ms.size() / 2];
  }
  const auto latest = engine.latest();
  nlohmann::json messages = nlohmann::json::array();
  for (const console::ConsoleMessage& m : engine.messages())
    messages.push_back({{"seconds", m.seconds}, {"error", m.error}, {"text", m.text}});
  writeJson(o.json, {{"redraws", st.render_ms.size()},
                     {"frames_shown", st.frames_shown},
                     {"redraw_median_ms", median},
                     {"engine_frames", latest ? latest->index : 0},
                     {"loop_fps", latest ? latest->loop_fps : 0.0},
                     {"messages", messages},
                     {"exit_code", code}});
  std::cout << "air console: " << st.render_ms.size() << " redraws (median " << median << " ms), "
            << (latest ? latest->index : 0) << " frames of the loop\n";
  return code;
}

void attach(CLI::App& sub, Action& chosen) {
  auto o = std::make_shared<ConsoleCliOptions>();
  sub.add_flag("--sim", o->sim, "On the virtual rig (the default; real devices: air run --front)");
  sub.add_option("--scene", o->engine.scene, "The virtual rig's scene (default: living_room)")
      ->type_name("NAME|FILE");
  sub.add_option("--seed", o->engine.seed, "The virtual rig's noise seed");
  sub.add_option("--rig", o->engine.rig_path,
                 "The rig calibration the pipeline uses (default: the scene's true rig)")
      ->type_name("FILE");
  sub.add_option("--app", o->app, "The application at start: checker, panorama or pipes")
      ->check(CLI::IsMember({"checker", "panorama", "pipes"}));
  sub.add_option("--settings", o->settings,
                 "Settings to start from, and what Save / Load use (default: air-console.yaml)")
      ->type_name("FILE");
  sub.add_option("--panorama", o->engine.panorama_file, "Equirectangular image for the panorama")
      ->type_name("FILE");
  sub.add_option("--layout", o->engine.layout_file, "Pipe layout YAML")->type_name("FILE");
  sub.add_option("--placement", o->engine.placement_file, "A saved pipe placement to start from")
      ->type_name("FILE");
  sub.add_option("--placement-file", o->window.placement_file,
                 "Where the placement buttons save and load (default: air-placement.yaml)")
      ->type_name("FILE");
  sub.add_option("--wizard-out", o->engine.wizard_out,
                 "Where the calibration wizard saves the rig (an existing file is kept as .bak; "
                 "default: rig.yaml)")
      ->type_name("FILE");
  sub.add_option("--projector-monitor", o->window.projector_monitor,
                 "Monitor of the projector output (index or name; default: the last of several, "
                 "else windowed)")
      ->type_name("NAME|INDEX");
  sub.add_flag("--no-projector", o->no_projector, "Do not open the projector output window");
  sub.add_option("--script", o->window.script,
                 "Play a list of actions (keys, sliders, buttons, waits, screenshots) and exit")
      ->type_name("FILE");
  sub.add_option("--screenshot", o->window.screenshot_dir, "Where the script's screenshots go")
      ->type_name("DIR");
  sub.add_option("--log", o->engine.log_file, "Append the console's messages to this file")
      ->type_name("FILE");
  sub.add_option("--max-fps", o->window.max_fps, "Redraw rate cap of the console (default 30)");
  sub.add_option("--cloud-stride", o->engine.cloud_stride,
                 "Every n-th depth pixel in the 3D view (default 2; 1: all of them, slower "
                 "without a GPU)")
      ->check(CLI::Range(1, 8));
  sub.add_option("--point-size", o->window.cloud_point_size, "Cloud point size, pixels")
      ->check(CLI::Range(1, 10));
  addJsonOption(sub, o->json);
  sub.callback([o, &chosen] { chosen = [o] { return run(*o); }; });
}

}  // namespace

Command consoleCommand() {
  return {"console",
          "The operator console: live 3D view, projector preview, rear view, controls, "
          "calibration wizard, pipe placement, panorama; the projector output in its own window",
          attach};
}

}  // namespace air::app
